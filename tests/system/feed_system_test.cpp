// The live feed of a real server on 127.0.0.1 port 0 (issue 14): a Beast
// WebSocket client subscribes to a building while a robot streams the
// simulator's moving run; positions arrive with the documented fields at no
// more than feed_rate_hz, the robot's join and leave appear; credentials
// are checked before the upgrade (401, 403, the subprotocol's); a
// subscriber that never reads is dropped while the robot is answered on
// time. Margins are generous; nothing asserts speed but "on time".
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "proto/conversions.h"
#include "recording/recording_reader.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/system/http_client.h"
#include "tests/system/raw_robot.h"
#include "tests/system/recording_streamer.h"
#include "tests/system/simulated_run.h"
#include "tests/system/test_credentials.h"
#include "vlp/v1/robot.pb.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using proto::MessageType;
using testing::RawRobot;
using Clock = std::chrono::steady_clock;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace http = beast::http;
using asio::ip::tcp;

constexpr const char* kBootstrapToken = "feed-system-bootstrap-admin";
constexpr int kFrames = 90;  // 3 s of the moving run at 30 Hz

// A WebSocket subscriber of the feed.
class FeedClient {
 public:
  using Decorate = std::function<void(websocket::request_type&)>;
  FeedClient(std::uint16_t port, const std::string& target, Decorate decorate, int receive_buffer_bytes = 0) {
    boost::system::error_code ec;
    ws_.next_layer().open(tcp::v4(), ec);
    if (receive_buffer_bytes > 0) {
      ws_.next_layer().set_option(asio::socket_base::receive_buffer_size(receive_buffer_bytes), ec);
    }
    ws_.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), ec);
    if (ec) {
      error_ = ec;
      return;
    }
    ws_.set_option(websocket::stream_base::decorator(std::move(decorate)));
    ws_.handshake(response_, "127.0.0.1", target, error_);
  }
  bool open() const { return !error_; }
  unsigned status() const { return response_.result_int(); }
  std::string header(http::field f) const { return std::string(response_[f]); }
  const boost::system::error_code& error() const { return error_; }

  // The next message, or nullopt at the deadline or the close.
  std::optional<json> next(std::chrono::milliseconds timeout) {
    buffer_.clear();
    bool done = false;
    boost::system::error_code read_ec;
    ws_.async_read(buffer_, [&](boost::system::error_code ec, std::size_t) {
      done = true;
      read_ec = ec;
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {
      boost::system::error_code ignored;
      ws_.next_layer().cancel(ignored);
      io_.restart();
      io_.run();
      return std::nullopt;
    }
    if (read_ec) {
      close_reason_ = ws_.reason();
      return std::nullopt;
    }
    return json::parse(beast::buffers_to_string(buffer_.data()), nullptr, false);
  }
  websocket::close_reason close_reason() const { return close_reason_; }
  void write(const std::string& text) {
    boost::system::error_code ignored;
    ws_.write(asio::buffer(text), ignored);
  }

 private:
  asio::io_context io_;
  websocket::stream<tcp::socket> ws_{io_};
  websocket::response_type response_;
  boost::system::error_code error_;
  beast::flat_buffer buffer_;
  websocket::close_reason close_reason_;
};

FeedClient::Decorate bearer(const std::string& token) {
  return [token](websocket::request_type& r) { r.set(http::field::authorization, "Bearer " + token); };
}

class FeedSystemTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::filesystem::path(testing::temp_dir("vlp-feed-", "suite"));
    auto recording = testing::simulated_moving_run(*root_ / "recording", kFrames);
    ASSERT_TRUE(recording.ok()) << recording.error().message;
    ASSERT_TRUE(recording->map);
    recording_ = new Recording(std::move(*recording));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*root_);
    delete recording_;
    delete root_;
  }

  void start(double feed_rate_hz) {
    dir_ = testing::temp_dir("vlp-feed-", "server");
    auto store = storage::MapStore::open(dir_ / "maps.db");
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE((*store)->put_map(*recording_->map).ok());
    for (const testing::TestCredential* c : {&reader_, &elsewhere_, &robots_}) testing::store_credential(**store, *c);
    server::ServerConfig config;
    // Plain TCP for the robots, chosen explicitly: these cases are about the
    // feed (HTTP); TLS has its own (tls_system_test.cpp).
    config.transport = transport::Kind::kPlain;
    config.listen_address = "127.0.0.1";
    config.port = 0;
    config.data_dir = dir_.string();
    config.admin_token = kBootstrapToken;
    config.worker_threads = 2;
    config.log_level = "warn";
    config.http_enabled = true;
    config.http_address = "127.0.0.1";
    config.http_port = 0;
    config.feed_rate_hz = feed_rate_hz;
    std::shared_ptr<storage::MapStore> shared = std::move(*store);
    server_ = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(shared),
                                               std::make_shared<server::StoreCredentialSource>(shared));
    ASSERT_TRUE(server_->start().ok());
  }
  void TearDown() override {
    if (server_) {
      server_->request_stop();
      server_->wait();
    }
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  std::string building() const { return recording_->meta.building; }
  std::string feed_target() const { return "/api/v1/buildings/" + building() + "/feed"; }

  std::unique_ptr<RawRobot> connect_robot(const std::string& robot_id) {
    auto r = std::make_unique<RawRobot>(server_->port());
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id(robot_id);
    h.set_building(building());
    h.set_credentials(robots_.token);
    *h.mutable_camera() = proto::ToProto(recording_->meta.camera);
    *h.mutable_mount() = proto::ToProto(recording_->meta.mount);
    EXPECT_TRUE(r->send(MessageType::kHello, h));
    auto welcome = r->next<v1::HelloReply>(MessageType::kHelloReply);
    EXPECT_TRUE(welcome && welcome->result() == v1::RESULT_CODE_OK) << (welcome ? welcome->message() : "no reply");
    return welcome && welcome->result() == v1::RESULT_CODE_OK ? std::move(r) : nullptr;
  }

  std::string metrics() const {
    auto m = testing::http_get(server_->http_port(), "/metrics");
    return m ? m->body() : std::string();
  }

  const testing::TestCredential reader_ = testing::make_test_credential("reader", auth::Role::kReadOnly, "");
  const testing::TestCredential elsewhere_ =
      testing::make_test_credential("hall-reader", auth::Role::kReadOnly, "another-hall");
  const testing::TestCredential robots_ =
      testing::make_test_credential("robots", auth::Role::kRobot, recording_->meta.building);
  static std::filesystem::path* root_;
  static Recording* recording_;
  std::filesystem::path dir_;
  std::unique_ptr<server::Server> server_;
};

std::filesystem::path* FeedSystemTest::root_ = nullptr;
Recording* FeedSystemTest::recording_ = nullptr;

TEST_F(FeedSystemTest, PositionsJoinsAndLeavesArriveAtTheRateWithTheDocumentedFields) {
  constexpr double kRateHz = 5.0;
  start(kRateHz);
  FeedClient feed(server_->http_port(), feed_target(), bearer(reader_.token));
  ASSERT_TRUE(feed.open()) << feed.error().message() << " status " << feed.status();
  auto snapshot = feed.next(2s);
  ASSERT_TRUE(snapshot);
  EXPECT_EQ((*snapshot)["version"], 1);
  EXPECT_EQ((*snapshot)["type"], "snapshot");
  EXPECT_EQ((*snapshot)["building"], building());
  EXPECT_TRUE((*snapshot)["robots"].empty());

  auto robot = connect_robot("r1");
  ASSERT_TRUE(robot);
  // 30 Hz for 3 s, as a robot streams.
  testing::RecordingStreamer s(*recording_);
  const auto began = Clock::now();
  for (int i = 0; i < kFrames; ++i) {
    ASSERT_TRUE(s.stream_one(*robot)) << "frame " << i;
    std::this_thread::sleep_until(began + i * 33ms);
  }
  const double streamed_s = std::chrono::duration<double>(Clock::now() - began).count();
  robot.reset();

  std::vector<json> positions;
  bool joined = false, left = false;
  while (!left) {
    auto m = feed.next(3s);
    ASSERT_TRUE(m) << "the session's leave never came";
    EXPECT_EQ((*m)["version"], 1);
    if ((*m)["type"] == "session_joined") {
      EXPECT_EQ((*m)["robot_id"], "r1");
      EXPECT_TRUE((*m)["connected_unix_ns"].is_number_integer());
      joined = true;
    } else if ((*m)["type"] == "position") {
      EXPECT_TRUE(joined) << "a position before the join";
      positions.push_back(*m);
    } else if ((*m)["type"] == "session_left") {
      left = true;
    }
  }
  EXPECT_TRUE(joined);
  ASSERT_GE(positions.size(), 5u) << "the moving run gives fixes";
  // At most one per 1/rate (the newest at each interval's end), so over the
  // run no more than rate x duration + the first and the last.
  EXPECT_LE(static_cast<double>(positions.size()), kRateHz * streamed_s + 2) << positions.size();
  EXPECT_GE(static_cast<double>(positions.size()), 0.5 * kRateHz * streamed_s) << positions.size();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const json& p = positions[i];
    EXPECT_EQ(p["building"], building());
    EXPECT_EQ(p["robot_id"], "r1");
    EXPECT_TRUE(p["session_id"].is_string());
    EXPECT_TRUE(p["t_ns"].is_number_integer());
    EXPECT_TRUE(p["answered_unix_ns"].is_number_integer());
    EXPECT_TRUE(p["pose"]["x_m"].is_number());
    EXPECT_TRUE(p["pose"]["yaw_rad"].is_number());
    EXPECT_EQ(p["covariance"].size(), 36u);
    EXPECT_TRUE(p["source"] == "vlp" || p["source"] == "odometry") << p["source"];
    EXPECT_TRUE(p["led_ids"].is_array());
    EXPECT_EQ(p["map_version"], 1);
    // (Their answered stamps may be closer than 1/rate: a pending position
    // goes out at its interval's end, however long ago it was answered. The
    // rate bounds when they are sent: the count above.)
  }
  EXPECT_NE(metrics().find("vlp_feed_subscribers 1\n"), std::string::npos);
}

TEST_F(FeedSystemTest, CredentialsAreCheckedBeforeTheUpgrade) {
  start(10.0);
  FeedClient none(server_->http_port(), feed_target(), [](websocket::request_type&) {});
  EXPECT_FALSE(none.open());
  EXPECT_EQ(none.status(), 401u);
  FeedClient elsewhere(server_->http_port(), feed_target(), bearer(elsewhere_.token));
  EXPECT_FALSE(elsewhere.open());
  EXPECT_EQ(elsewhere.status(), 403u) << "a credential of another building";
  FeedClient robot(server_->http_port(), feed_target(), bearer(robots_.token));
  EXPECT_EQ(robot.status(), 403u) << "a robot credential reads nothing";
  FeedClient unknown(server_->http_port(), "/api/v1/buildings/no-such-building/feed", bearer(reader_.token));
  EXPECT_EQ(unknown.status(), 404u);
  FeedClient half(server_->http_port(), feed_target(), [this](websocket::request_type& r) {
    r.set(http::field::sec_websocket_protocol, "vlp.bearer." + reader_.token);
  });
  EXPECT_EQ(half.status(), 400u) << "a bearer subprotocol without vlp.feed.v1";

  // A browser's way: the credential as a subprotocol, answered with vlp.feed.v1.
  FeedClient browser(server_->http_port(), feed_target(), [this](websocket::request_type& r) {
    r.set(http::field::sec_websocket_protocol, "vlp.feed.v1, vlp.bearer." + reader_.token);
  });
  ASSERT_TRUE(browser.open()) << browser.error().message() << " status " << browser.status();
  EXPECT_EQ(browser.header(http::field::sec_websocket_protocol), "vlp.feed.v1");
  auto snapshot = browser.next(2s);
  ASSERT_TRUE(snapshot);
  EXPECT_EQ((*snapshot)["type"], "snapshot");

  // Without an upgrade: 426, a JSON error.
  auto plain = testing::http_get(server_->http_port(), feed_target(), reader_.token);
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->status, 426u) << plain->body();
  EXPECT_EQ(json::parse(plain->body())["error"]["code"], 426);
  const std::string text = metrics();
  EXPECT_NE(text.find("vlp_http_requests_total{code=\"401\"} 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("vlp_http_requests_total{code=\"101\"} 1\n"), std::string::npos);
  EXPECT_NE(text.find("vlp_http_requests_total{code=\"426\"} 1\n"), std::string::npos);
}

TEST_F(FeedSystemTest, ASubscriberThatSendsDataIsClosed) {
  start(10.0);
  FeedClient chatty(server_->http_port(), feed_target(), bearer(reader_.token));
  ASSERT_TRUE(chatty.open());
  ASSERT_TRUE(chatty.next(2s));  // the snapshot
  chatty.write("hello");
  EXPECT_FALSE(chatty.next(3s));
  EXPECT_EQ(chatty.close_reason().code, websocket::close_code::policy_error);
  EXPECT_NE(metrics().find("vlp_feed_subscribers_dropped_total{reason=\"client_message\"} 1\n"), std::string::npos);
}

TEST_F(FeedSystemTest, ASubscriberThatNeverReadsIsDroppedWhileTheRobotIsAnsweredOnTime) {
  start(100.0);
  // A small receive buffer, and no read after the handshake.
  FeedClient stuck(server_->http_port(), feed_target(), bearer(reader_.token), 4096);
  ASSERT_TRUE(stuck.open());
  FeedClient reader(server_->http_port(), feed_target(), bearer(reader_.token));
  ASSERT_TRUE(reader.open());
  auto robot = connect_robot("r1");
  ASSERT_TRUE(robot);
  testing::RecordingStreamer s(*recording_);
  Clock::duration slowest{};
  const auto began = Clock::now();
  bool dropped = false;
  int frames = 0;
  while (!dropped && Clock::now() - began < 30s) {
    const auto round_trip = s.stream_one(*robot);
    ASSERT_TRUE(round_trip) << "frame " << frames;
    slowest = std::max(slowest, *round_trip);
    ++frames;
    if (frames % 50 == 0) {
      const std::string text = metrics();
      dropped = text.find("vlp_feed_subscribers_dropped_total{reason=\"slow\"} 1\n") != std::string::npos ||
                text.find("vlp_feed_subscribers_dropped_total{reason=\"timeout\"} 1\n") != std::string::npos;
    }
  }
  EXPECT_TRUE(dropped) << "after " << frames << " frames";
  EXPECT_LT(slowest, 1s) << "the robot waited for the feed";
  // The subscriber that reads still gets positions.
  int positions = 0;
  for (int i = 0; i < 400 && positions == 0; ++i) {
    auto m = reader.next(2s);
    ASSERT_TRUE(m) << "the reading subscriber was closed too";
    if ((*m)["type"] == "position") ++positions;
  }
  EXPECT_GT(positions, 0);
}

}  // namespace
}  // namespace vlp
