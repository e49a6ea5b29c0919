// vlp-server against a hostile client on loopback (issue 13, "Deadlines and
// budgets"): each case is one an attacker found against the server before
// these limits, and each asserts the outcome (the code, the close, the
// reply that still comes), with deadlines shrunk through the config and
// generous margins; nothing asserts an upper bound on speed that a loaded
// machine could miss. A well-behaved robot is answered after every case.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"
#include "proto/conversions.h"
#include "server/descriptor_budget.h"
#include "server/http_server.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "sim/scenario.h"
#include "storage/map_store.h"
#include "tests/system/raw_client.h"
#include "tests/system/simulated_run.h"
#include "tests/system/test_credentials.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
using proto::MessageType;
using testing::describe;
using testing::expect_error;
using testing::parse_as;
using testing::RawClient;
using Clock = std::chrono::steady_clock;

// The bootstrap token only manages credentials; robots and the admin
// present stored credentials, checked against the store like any other.
constexpr const char* kBootstrapToken = "hostile-test-bootstrap-admin";

const sim::ScenarioSpec& scenario() {
  static const sim::ScenarioSpec spec = [] {
    sim::ScenarioOptions options;
    options.size = 2;
    auto s = sim::make_scenario("moving", options);
    EXPECT_TRUE(s.ok());
    return std::move(*s);
  }();
  return spec;
}

const testing::TestCredential& robot_credential() {
  static const testing::TestCredential c =
      testing::make_test_credential("hostile-robot", auth::Role::kRobot, scenario().building);
  return c;
}

const testing::TestCredential& admin_credential() {
  static const testing::TestCredential c =
      testing::make_test_credential("hostile-admin", auth::Role::kServerAdmin, "");
  return c;
}

struct TestServer {
  std::filesystem::path dir;
  std::unique_ptr<server::Server> server;
  ~TestServer() {
    if (server) {
      server->request_stop();
      server->wait();
    }
    std::filesystem::remove_all(dir);
  }
  std::uint16_t port() const { return server->port(); }
};

// Short deadlines: handshake 1 s, message 1 s; the throttle fast.
server::ServerConfig test_config(const std::filesystem::path& dir) {
  server::ServerConfig config;
  // Plain TCP, chosen explicitly: these cases are about the wire protocol;
  // TLS has its own (tls_system_test.cpp).
  config.transport = transport::Kind::kPlain;
  config.listen_address = "127.0.0.1";
  config.port = 0;
  config.data_dir = dir.string();
  config.admin_token = kBootstrapToken;
  config.worker_threads = 2;
  config.handshake_timeout_ms = 1000;
  config.message_timeout_ms = 1000;
  config.limits.idle_timeout_ms = 30000;
  config.credential_throttle.first_delay_ms = 20;
  config.credential_throttle.max_delay_ms = 200;
  return config;
}

std::unique_ptr<TestServer> start(const std::string& name,
                                  const std::function<void(server::ServerConfig&)>& adjust = {}) {
  auto t = std::make_unique<TestServer>();
  t->dir = testing::temp_dir("vlp-hostile-", name);
  auto store = storage::MapStore::open(t->dir / "maps.db");
  EXPECT_TRUE(store.ok()) << store.error().message;
  if (!store.ok()) return nullptr;
  LedMap map = scenario().map;
  map.building = scenario().building;
  auto put = (*store)->put_map(map);
  EXPECT_TRUE(put.ok()) << put.error().message;
  testing::store_credential(**store, robot_credential());
  testing::store_credential(**store, admin_credential());
  server::ServerConfig config = test_config(t->dir);
  if (adjust) adjust(config);
  std::shared_ptr<storage::MapStore> shared = std::move(*store);
  t->server = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(shared),
                                               std::make_shared<server::StoreCredentialSource>(shared));
  const Status started = t->server->start();
  EXPECT_TRUE(started.ok()) << started.error().message;
  if (!started.ok()) return nullptr;
  return t;
}

v1::Hello hello(const std::string& robot_id, const std::string& token = robot_credential().token) {
  v1::Hello h;
  h.set_protocol_version(1);
  h.set_robot_id(robot_id);
  h.set_building(scenario().building);
  h.set_credentials(token);
  *h.mutable_camera() = proto::ToProto(scenario().camera);
  *h.mutable_mount() = proto::ToProto(scenario().mount);
  return h;
}

::testing::AssertionResult hello_ok(RawClient& client, const std::string& robot_id) {
  if (!client.send(MessageType::kHello, hello(robot_id))) return ::testing::AssertionFailure() << "send failed";
  const auto r = client.read();
  if (!r || r->type != MessageType::kHelloReply) return ::testing::AssertionFailure() << describe(r);
  const auto reply = parse_as<v1::HelloReply>(*r);
  if (!reply || reply->result() != v1::RESULT_CODE_OK) return ::testing::AssertionFailure() << describe(r);
  return ::testing::AssertionSuccess();
}

std::unique_ptr<RawClient> robot(std::uint16_t port, const std::string& robot_id) {
  auto client = std::make_unique<RawClient>(port);
  EXPECT_TRUE(client->connected());
  EXPECT_TRUE(hello_ok(*client, robot_id));
  return client;
}

::testing::AssertionResult pings(RawClient& client, std::uint64_t nonce) {
  v1::Ping ping;
  ping.set_nonce(nonce);
  if (!client.send(MessageType::kPing, ping)) return ::testing::AssertionFailure() << "send failed";
  const auto r = client.read();
  if (!r || r->type != MessageType::kPong) return ::testing::AssertionFailure() << "no Pong: " << describe(r);
  return ::testing::AssertionSuccess();
}

v1::AdminRequest admin_request(const std::string& token, std::uint64_t id = 1) {
  v1::AdminRequest request;
  request.set_request_id(id);
  request.set_credentials(token);
  request.mutable_map_list();
  return request;
}

std::optional<v1::AdminReply> admin_reply(RawClient& client) {
  const auto r = client.read();
  if (!r || r->type != MessageType::kAdminReply) {
    ADD_FAILURE() << "expected an AdminReply, got " << describe(r);
    return std::nullopt;
  }
  return parse_as<v1::AdminReply>(*r);
}

// ---- 1. one deadline per message, from its first byte ---------------------------

TEST(HostileClient, ABodyTrickledAByteAtATimeIsClosedByTheMessageDeadline) {
  auto t = start("slowloris");
  ASSERT_TRUE(t);
  auto good = robot(t->port(), "good");
  auto slow = robot(t->port(), "slow");
  // A Yaw that promises 200 bytes and sends one every 100 ms: every read
  // used to restart the body timeout, so it lived for ever.
  const auto started = Clock::now();
  ASSERT_TRUE(slow->send_header(MessageType::kYaw, 200));
  std::optional<testing::Received> answer;
  for (int i = 0; i < 100 && !answer; ++i) {
    if (!slow->send_bytes({0x08})) break;
    answer = slow->read(100ms);
    if (slow->closed()) break;
  }
  ASSERT_TRUE(answer) << "still open after " << std::chrono::duration<double>(Clock::now() - started).count() << " s";
  const auto e = parse_as<v1::Error>(*answer);
  ASSERT_TRUE(e) << describe(answer);
  EXPECT_EQ(e->code(), v1::RESULT_CODE_TRUNCATED_MESSAGE) << describe(answer);
  EXPECT_TRUE(e->fatal());
  EXPECT_TRUE(slow->wait_closed(5s));
  // 1 s deadline; the margin is for a loaded machine.
  EXPECT_LT(Clock::now() - started, 6s);
  EXPECT_TRUE(pings(*good, 1));
}

// ---- 2. handshake deadline; every message counts ---------------------------------

TEST(HostileClient, PingsWithoutACredentialAreClosedByTheHandshakeDeadline) {
  auto t = start("pings");
  ASSERT_TRUE(t);
  auto good = robot(t->port(), "good");
  RawClient pinger(t->port());
  ASSERT_TRUE(pinger.connected());
  const auto started = Clock::now();
  // A Ping every 300 ms: answered, but it holds the connection no longer
  // than the handshake deadline (1 s) and at most 8 messages.
  bool closed = false;
  bool deadline_error = false;
  for (int i = 0; i < 40 && !closed; ++i) {
    v1::Ping ping;
    ping.set_nonce(static_cast<std::uint64_t>(i + 1));
    pinger.send(MessageType::kPing, ping);
    for (auto r = pinger.read(300ms); r; r = pinger.read(1ms)) {
      if (r->type == MessageType::kError) {
        const auto e = parse_as<v1::Error>(*r);
        ASSERT_TRUE(e);
        EXPECT_EQ(e->code(), v1::RESULT_CODE_HANDSHAKE_REQUIRED) << describe(r);
        EXPECT_TRUE(e->fatal());
        // The deadline, not the message count (4 Pings in 1 s): it used to
        // stay open as long as the Pings came.
        EXPECT_NE(e->message().find("handshake_timeout_ms"), std::string::npos) << e->message();
        deadline_error = true;
      }
    }
    closed = pinger.closed();
    if (!closed) std::this_thread::sleep_for(300ms);
  }
  EXPECT_TRUE(deadline_error);
  EXPECT_TRUE(closed || pinger.wait_closed(5s));
  EXPECT_LT(Clock::now() - started, 8s);
  EXPECT_TRUE(pings(*good, 2));
}

TEST(HostileClient, EveryMessageBeforeACredentialCountsAndTheEighthIsFatal) {
  auto t = start("count");
  ASSERT_TRUE(t);
  {
    // Pings and Pongs used not to count.
    RawClient c(t->port());
    for (int i = 0; i < 7; ++i) {
      v1::Ping ping;
      ping.set_nonce(static_cast<std::uint64_t>(i + 1));
      ASSERT_TRUE(c.send(MessageType::kPing, ping));
      const auto r = c.read();
      ASSERT_TRUE(r && r->type == MessageType::kPong) << describe(r);
    }
    ASSERT_TRUE(c.send(MessageType::kPong, v1::Pong{}));
    EXPECT_TRUE(expect_error(c, v1::RESULT_CODE_HANDSHAKE_REQUIRED, true));
    EXPECT_TRUE(c.wait_closed(5s));
  }
  {
    // Nor did bodies that do not parse.
    RawClient c(t->port());
    for (int i = 0; i < 7; ++i) {
      ASSERT_TRUE(c.send_raw(MessageType::kHello, "\xff\xff\xff"));
      EXPECT_TRUE(expect_error(c, v1::RESULT_CODE_MALFORMED_MESSAGE, false)) << i;
    }
    ASSERT_TRUE(c.send_raw(MessageType::kHello, "\xff\xff\xff"));
    EXPECT_TRUE(expect_error(c, v1::RESULT_CODE_MALFORMED_MESSAGE, true));
    EXPECT_TRUE(c.wait_closed(5s));
  }
  auto good = robot(t->port(), "good");
  EXPECT_TRUE(pings(*good, 3));
}

TEST(HostileClient, AWrongAdminTokenDoesNotMakeAnAdminConnection) {
  auto t = start("mode");
  ASSERT_TRUE(t);
  RawClient c(t->port());
  ASSERT_TRUE(c.send(MessageType::kAdminRequest, admin_request("wrong")));
  const auto reply = admin_reply(c);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED) << reply->message();
  // Still unauthenticated: a robot's Hello is what it is, not "a Hello on an
  // admin connection".
  EXPECT_TRUE(hello_ok(c, "after-a-wrong-admin-token"));
  EXPECT_TRUE(pings(c, 4));
}

// ---- 3. no amplification before a credential ------------------------------------

TEST(HostileClient, ALargeBodyBeforeACredentialIsRefusedFromItsHeader) {
  auto t = start("amplification");
  ASSERT_TRUE(t);
  auto good = robot(t->port(), "good");
  // Four 4 MB AdminRequests with a wrong token once cost 147 MB and stalled
  // the robot's Ping: now each is refused before its body is read.
  std::vector<std::unique_ptr<RawClient>> attackers;
  for (int i = 0; i < 4; ++i) {
    attackers.push_back(std::make_unique<RawClient>(t->port()));
    ASSERT_TRUE(attackers.back()->send_header(MessageType::kAdminRequest, 4u << 20));
  }
  for (auto& a : attackers) {
    EXPECT_TRUE(expect_error(*a, v1::RESULT_CODE_MESSAGE_TOO_LARGE, true));
    EXPECT_TRUE(a->wait_closed(5s));
  }
  EXPECT_TRUE(pings(*good, 5));
}

TEST(HostileClient, ALargeRequestAfterTheTokenIsReadAndAnswered) {
  auto t = start("large-after-auth");
  ASSERT_TRUE(t);
  RawClient admin(t->port());
  ASSERT_TRUE(admin.send(MessageType::kAdminRequest, admin_request(admin_credential().token, 1)));
  const auto first = admin_reply(admin);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->result(), v1::RESULT_CODE_OK) << first->message();
  // A map upload of ~1 MB (parsed on the worker pool, past the 64 KiB that
  // holds before the token): answered, whatever the store makes of it.
  v1::AdminRequest put;
  put.set_request_id(2);
  put.set_credentials(admin_credential().token);
  v1::LedMap* map = put.mutable_map_put()->mutable_map();
  map->set_building("huge");
  for (int i = 0; i < 80000; ++i) map->add_leds()->set_id(static_cast<std::uint32_t>(i + 1));
  ASSERT_GT(put.ByteSizeLong(), 256u * 1024u);
  ASSERT_TRUE(admin.send(MessageType::kAdminRequest, put));
  const auto reply = admin_reply(admin);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->request_id(), 2u);
}

// ---- 4. brute force ---------------------------------------------------------------

TEST(HostileClient, WrongTokensSlowDownCloseTheConnectionAndOutliveReconnecting) {
  auto t = start("brute-force", [](server::ServerConfig& c) {
    c.credential_throttle.first_delay_ms = 50;
    c.credential_throttle.max_delay_ms = 400;
    c.credential_throttle.max_failures_per_address = 5;
    c.credential_throttle.forget_interval_ms = 600'000;
    c.handshake_timeout_ms = 5000;
  });
  ASSERT_TRUE(t);
  auto good = robot(t->port(), "good");
  {
    // One connection: three wrong tokens, each answered later than the last
    // (50, 100, 200 ms), the third fatally; it used to take 2,000 in 1.1 s.
    RawClient c(t->port());
    const auto started = Clock::now();
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(c.send(MessageType::kAdminRequest, admin_request("guess-" + std::to_string(i))));
      const auto reply = admin_reply(c);
      ASSERT_TRUE(reply);
      EXPECT_EQ(reply->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
    }
    EXPECT_GE(Clock::now() - started, 350ms);  // a lower bound: cannot flake on a slow machine
    EXPECT_TRUE(c.wait_closed(5s));
  }
  {
    // Reconnecting does not start over: two more from the same address ...
    RawClient c(t->port());
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(c.send(MessageType::kAdminRequest, admin_request("again-" + std::to_string(i))));
      const auto reply = admin_reply(c);
      ASSERT_TRUE(reply);
      EXPECT_EQ(reply->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
    }
  }
  {
    // ... and the address is locked out: even the right token is not
    // checked, and the reply says when to try again.
    RawClient c(t->port());
    ASSERT_TRUE(c.send(MessageType::kAdminRequest, admin_request(admin_credential().token)));
    const auto reply = admin_reply(c);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
    EXPECT_NE(reply->message().find("try again in"), std::string::npos) << reply->message();
    EXPECT_TRUE(c.wait_closed(5s));
    RawClient r(t->port());
    ASSERT_TRUE(r.send(MessageType::kHello, hello("locked-out")));
    const auto hr = r.read();
    ASSERT_TRUE(hr && hr->type == MessageType::kHelloReply) << describe(hr);
    EXPECT_EQ(parse_as<v1::HelloReply>(*hr)->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
  }
  // A session admitted before is not affected.
  EXPECT_TRUE(pings(*good, 6));
}

// The store-backed credentials meet the same throttle: a vlp1 credential
// whose secret is wrong is a failure like any other (answered late, the 3rd
// on a connection fatal), and so is a wrong credential in a later request of
// an admin connection, since each request carries its own. A valid
// credential refused for its role is no guess and is not slowed.
TEST(HostileClient, WrongStoredCredentialsAreThrottledOnEveryRequest) {
  auto t = start("stored-credentials", [](server::ServerConfig& c) {
    c.credential_throttle.first_delay_ms = 100;
    c.credential_throttle.max_delay_ms = 400;
  });
  ASSERT_TRUE(t);
  std::string wrong_secret = robot_credential().token;
  wrong_secret.back() = wrong_secret.back() == 'A' ? 'B' : 'A';
  {
    RawClient c(t->port());
    const auto started = Clock::now();
    ASSERT_TRUE(c.send(MessageType::kHello, hello("guesser", wrong_secret)));
    const auto r = c.read();
    ASSERT_TRUE(r && r->type == MessageType::kHelloReply) << describe(r);
    EXPECT_EQ(parse_as<v1::HelloReply>(*r)->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED);
    EXPECT_GE(Clock::now() - started, 90ms) << "a wrong stored credential was answered at once";
    EXPECT_TRUE(c.wait_closed(5s));
  }
  RawClient admin(t->port());
  ASSERT_TRUE(admin.send(MessageType::kAdminRequest, admin_request(admin_credential().token, 1)));
  const auto first = admin_reply(admin);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->result(), v1::RESULT_CODE_OK) << first->message();
  // A robot's credential on the admin connection: refused for its role, at once.
  {
    const auto started = Clock::now();
    ASSERT_TRUE(admin.send(MessageType::kAdminRequest, admin_request(robot_credential().token, 2)));
    const auto reply = admin_reply(admin);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->result(), v1::RESULT_CODE_PERMISSION_DENIED) << reply->message();
    EXPECT_LT(Clock::now() - started, 5s);
  }
  // Three wrong ones: each answered late (the address remembers the Hello's
  // failure too), the third fatally.
  const auto started = Clock::now();
  for (std::uint64_t id = 3; id <= 5; ++id) {
    ASSERT_TRUE(admin.send(MessageType::kAdminRequest, admin_request(wrong_secret, id)));
    const auto reply = admin_reply(admin);
    ASSERT_TRUE(reply);
    EXPECT_EQ(reply->request_id(), id);
    EXPECT_EQ(reply->result(), v1::RESULT_CODE_AUTHENTICATION_FAILED) << reply->message();
  }
  EXPECT_GE(Clock::now() - started, 300ms);  // a lower bound: cannot flake on a slow machine
  EXPECT_TRUE(admin.wait_closed(5s));
}

// ---- 6. the documented codes for decompression bombs -----------------------------

v1::Frame frame_with_crop(std::uint64_t frame_id, TimeNs t_ns, v1::ImageEncoding encoding, std::string data,
                          std::uint32_t width, std::uint32_t height) {
  v1::Frame f;
  f.set_frame_id(frame_id);
  f.set_t_ns(t_ns);
  f.set_sensor_width_px(static_cast<std::uint32_t>(scenario().camera.width_px));
  f.set_sensor_height_px(static_cast<std::uint32_t>(scenario().camera.height_px));
  v1::Crop* c = f.add_crops();
  c->set_width_px(width);
  c->set_height_px(height);
  c->set_encoding(encoding);
  c->set_data(std::move(data));
  return f;
}

GrayImage noise(int w, int h) {
  GrayImage image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<std::uint8_t>(i * 37 % 251);
  return image;
}

TEST(HostileClient, CropsThatInflatePastTheirDeclaredSizeAreImageTooLarge) {
  auto t = start("bombs");
  ASSERT_TRUE(t);
  auto r = robot(t->port(), "bomber");
  // zstd: the frame header states 40x20 (as declared), the blocks hold 40x30.
  auto zstd = *encode_zstd_gray8(noise(40, 30).view());
  const std::uint8_t descriptor = zstd[4];
  ASSERT_EQ(descriptor >> 6, 1);  // a two-byte content size field
  const std::size_t at = 5 + (((descriptor >> 5) & 1u) ? 0 : 1);
  zstd[at] = static_cast<std::uint8_t>((800 - 256) & 0xff);
  zstd[at + 1] = static_cast<std::uint8_t>((800 - 256) >> 8);
  ASSERT_TRUE(r->send(MessageType::kFrame,
                      frame_with_crop(11, 2'000'000'000, v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD,
                                      std::string(zstd.begin(), zstd.end()), 40, 20)));
  const auto z = r->read();
  ASSERT_TRUE(z && z->type == MessageType::kError) << describe(z);
  EXPECT_EQ(parse_as<v1::Error>(*z)->code(), v1::RESULT_CODE_IMAGE_TOO_LARGE) << describe(z);
  EXPECT_EQ(parse_as<v1::Error>(*z)->frame_id(), 11u);
  // PNG: the IHDR says 39x30, the image data inflates to 40x30's rows.
  auto png = *encode_png_gray8(noise(40, 30).view());
  png[16] = 0;
  png[17] = 0;
  png[18] = 0;
  png[19] = 39;
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 12; i < 29; ++i) {
    crc ^= png[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  crc ^= 0xFFFFFFFFu;
  for (int k = 0; k < 4; ++k) png[29 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(crc >> (24 - 8 * k));
  ASSERT_TRUE(r->send(MessageType::kFrame, frame_with_crop(12, 2'100'000'000, v1::IMAGE_ENCODING_PNG,
                                                            std::string(png.begin(), png.end()), 39, 30)));
  const auto p = r->read();
  ASSERT_TRUE(p && p->type == MessageType::kError) << describe(p);
  EXPECT_EQ(parse_as<v1::Error>(*p)->code(), v1::RESULT_CODE_IMAGE_TOO_LARGE) << describe(p);
  EXPECT_EQ(parse_as<v1::Error>(*p)->frame_id(), 12u);
  EXPECT_TRUE(pings(*r, 7));
}

// ---- 7. time stamps within a named range -----------------------------------------

TEST(HostileClient, TimeStampsOutsideTheRangeAreRefusedAtTheEdge) {
  auto t = start("stamps");
  ASSERT_TRUE(t);
  auto r = robot(t->port(), "time-traveller");
  v1::Yaw yaw;
  yaw.set_t_ns(std::numeric_limits<std::int64_t>::max());
  yaw.set_yaw_rad(0.1);
  ASSERT_TRUE(r->send(MessageType::kYaw, yaw));
  EXPECT_TRUE(expect_error(*r, v1::RESULT_CODE_INVALID_VALUE, false));
  v1::Odometry odometry;
  odometry.set_t_ns(std::numeric_limits<std::int64_t>::min());
  ASSERT_TRUE(r->send(MessageType::kOdometry, odometry));
  EXPECT_TRUE(expect_error(*r, v1::RESULT_CODE_INVALID_VALUE, false));
  v1::Frame frame = frame_with_crop(21, 0, v1::IMAGE_ENCODING_RAW_GRAY8, std::string(16, '\0'), 4, 4);
  ASSERT_TRUE(r->send(MessageType::kFrame, frame));
  const auto f = r->read();
  ASSERT_TRUE(f && f->type == MessageType::kError) << describe(f);
  EXPECT_EQ(parse_as<v1::Error>(*f)->code(), v1::RESULT_CODE_INVALID_VALUE) << describe(f);
  EXPECT_EQ(parse_as<v1::Error>(*f)->frame_id(), 21u);
  // In-range stamps after them are taken (the refused ones did not become
  // the stream's newest).
  yaw.set_t_ns(1'000'000'000);
  ASSERT_TRUE(r->send(MessageType::kYaw, yaw));
  EXPECT_TRUE(pings(*r, 8));
}

// ---- 5. descriptors ---------------------------------------------------------------

// Counts log lines that mention `word`, to tell "logged once" from a flood.
class CountingSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit CountingSink(std::string word) : word_(std::move(word)) {}
  int count() const { return count_.load(); }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (std::string_view(msg.payload.data(), msg.payload.size()).find(word_) != std::string_view::npos) ++count_;
  }
  void flush_() override {}

 private:
  std::string word_;
  std::atomic<int> count_{0};
};

class DescriptorLimit {
 public:
  explicit DescriptorLimit(rlim_t soft) {
    getrlimit(RLIMIT_NOFILE, &saved_);
    rlimit lowered = saved_;
    lowered.rlim_cur = soft;
    ok_ = setrlimit(RLIMIT_NOFILE, &lowered) == 0;
  }
  ~DescriptorLimit() { setrlimit(RLIMIT_NOFILE, &saved_); }
  bool ok() const { return ok_; }

 private:
  rlimit saved_{};
  bool ok_ = false;
};

std::size_t open_descriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

TEST(HostileClient, MaxConnectionsAboveTheDescriptorLimitRefusesToStart) {
  DescriptorLimit limit(1024);
  ASSERT_TRUE(limit.ok());
  const auto dir = testing::temp_dir("vlp-hostile-", "nofile");
  auto store = storage::MapStore::open(dir / "maps.db");
  ASSERT_TRUE(store.ok());
  server::ServerConfig config = test_config(dir);
  config.max_connections = 2000;
  server::Server s(config, std::make_shared<server::StoreMapSource>(std::move(*store)));
  const Status started = s.start();
  ASSERT_FALSE(started.ok()) << "started with max_connections 2000 and 1024 descriptors";
  EXPECT_NE(started.error().message.find("max_connections 2000"), std::string::npos) << started.error().message;
  EXPECT_NE(started.error().message.find("1024"), std::string::npos) << started.error().message;
  std::filesystem::remove_all(dir);
}

TEST(HostileClient, AtTheDescriptorLimitEveryListenerBacksOffAndLogsOnce) {
  auto sink = std::make_shared<CountingSink>("accept failed");
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("counting", sink));
  {
    // The credentials first: making them may open descriptors (the random
    // source) that would otherwise come out of the room below.
    ASSERT_FALSE(robot_credential().token.empty());
    ASSERT_FALSE(admin_credential().token.empty());
    // Room for the server, the good robot and some 40 connections.
    DescriptorLimit limit(static_cast<rlim_t>(open_descriptors() + 160));
    ASSERT_TRUE(limit.ok());
    auto t = start("emfile", [](server::ServerConfig& c) {
      c.max_connections = 60;
      c.http_enabled = true;
      c.http_address = "127.0.0.1";
      c.http_port = 0;
      c.handshake_timeout_ms = 30000;
    });
    ASSERT_TRUE(t);
    auto good = robot(t->port(), "good");
    // Connections until this process (client and server share it) is out
    // of descriptors.
    std::vector<std::unique_ptr<RawClient>> held;
    for (int i = 0; i < 1000; ++i) {
      // Out of descriptors either at the client's socket (not connected)
      // or already at its io_context's epoll and eventfd (an exception);
      // where depends on how many descriptors the server holds.
      std::unique_ptr<RawClient> c;
      try {
        c = std::make_unique<RawClient>(t->port());
      } catch (const std::exception&) {  // boost::system::system_error
        break;
      }
      if (!c->connected()) break;
      held.push_back(std::move(c));
    }
    ASSERT_FALSE(held.empty());
    // An HTTP (/metrics) connection the server cannot accept: its listener
    // used to spin and log each attempt. Exactly one descriptor is left
    // for the connecting socket, none for the server's accept (a client
    // given back, then every descriptor but one taken: how many a client
    // frees and the server holds varies from run to run).
    held.pop_back();  // a refused one: its server side is closed already
    std::vector<int> filler;
    for (int fd = ::dup(STDERR_FILENO); fd >= 0; fd = ::dup(STDERR_FILENO)) filler.push_back(fd);
    ASSERT_FALSE(filler.empty());
    ::close(filler.back());
    filler.pop_back();
    const int metrics = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(metrics, 0);
    sockaddr_in http{};
    http.sin_family = AF_INET;
    http.sin_port = htons(t->server->http_port());
    http.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    // The kernel completes the TCP handshake; the server's accept has no descriptor.
    ASSERT_EQ(::connect(metrics, reinterpret_cast<const sockaddr*>(&http), sizeof http), 0);
    std::this_thread::sleep_for(1500ms);
    const int logged = sink->count();
    EXPECT_LE(logged, 4) << "accept failures logged " << logged << " times in 1.5 s";
    EXPECT_GE(logged, 1) << "the episode is logged";
    for (int fd : filler) ::close(fd);
    ::close(metrics);
    held.clear();
    // Serving on: the robot that was connected is answered at once.
    EXPECT_TRUE(pings(*good, 9));
    auto later = robot(t->port(), "later");
    EXPECT_TRUE(pings(*later, 10));
  }
  spdlog::set_default_logger(previous);
}

TEST(HostileClient, HttpConnectionsOverTheCapAreClosedAtOnce) {
  auto t = start("metrics-cap", [](server::ServerConfig& c) {
    c.http_enabled = true;
    c.http_address = "127.0.0.1";
    c.http_port = 0;
  });
  ASSERT_TRUE(t);
  // Silent scrapers hold their connections (the request timeout is 5 s).
  std::vector<std::unique_ptr<RawClient>> silent;
  for (std::size_t i = 0; i < server::kMaxHttpConnections; ++i) {
    silent.push_back(std::make_unique<RawClient>(t->server->http_port()));
    ASSERT_TRUE(silent.back()->connected());
  }
  std::this_thread::sleep_for(200ms);
  RawClient over(t->server->http_port());
  ASSERT_TRUE(over.connected());
  // Closed unanswered: a read sees the end at once, not a timeout.
  EXPECT_TRUE(over.wait_closed(3s));
  EXPECT_FALSE(silent.front()->wait_closed(200ms)) << "the ones within the cap stay open";
}

}  // namespace
}  // namespace vlp
