// Positions to a real mosquitto (issue 14): a broker on a free loopback
// port, a real server on 127.0.0.1 port 0 with MQTT on, a robot streaming
// the simulator's moving run, and mosquitto_sub as the integrator. The
// payload has the feed's fields on the robot's topic (its id's '/' and '+'
// encoded); a broker that is down at start, one killed mid-run and one that
// refuses the login never slow the robot, and the first two are published
// to once they are back. If mosquitto is not installed, the tests fail
// saying so (CI installs it through deploy/install-deps.sh).
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "proto/conversions.h"
#include "recording/recording_reader.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/system/http_client.h"
#include "tests/system/mosquitto_broker.h"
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

constexpr const char* kBootstrapToken = "mqtt-system-bootstrap-admin";
constexpr int kFrames = 90;  // 3 s of the moving run at 30 Hz, looped
// Far above a loaded machine's round trip; the robot was kept waiting if
// one took this long.
constexpr auto kOnTime = 1s;

class MqttSystemTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::filesystem::path(testing::temp_dir("vlp-mqtt-", "suite"));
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

  void SetUp() override {
    const auto broker = testing::find_program("mosquitto");
    const auto sub = testing::find_program("mosquitto_sub");
    ASSERT_TRUE(broker) << testing::missing_mosquitto_message("mosquitto");
    ASSERT_TRUE(sub) << testing::missing_mosquitto_message("mosquitto_sub");
    broker_binary_ = *broker;
    sub_binary_ = *sub;
    dir_ = testing::temp_dir("vlp-mqtt-", "server");
    broker_port_ = testing::free_loopback_port();
    ASSERT_NE(broker_port_, 0);
  }

  void start_server(const std::function<void(server::MqttSettings&)>& change = {}) {
    auto store = storage::MapStore::open(dir_ / "maps.db");
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE((*store)->put_map(*recording_->map).ok());
    testing::store_credential(**store, robots_);
    server::ServerConfig config;
    // Plain TCP for the robot, chosen explicitly: these cases are about
    // MQTT; TLS has its own (tls_system_test.cpp).
    config.transport = transport::Kind::kPlain;
    config.listen_address = "127.0.0.1";
    config.port = 0;
    config.data_dir = dir_.string();
    config.admin_token = kBootstrapToken;
    config.allow_test_tokens = true;
    config.worker_threads = 2;
    config.log_level = "warn";
    config.http_enabled = true;
    config.http_address = "127.0.0.1";
    config.http_port = 0;
    config.mqtt.enabled = true;
    config.mqtt.host = "127.0.0.1";
    config.mqtt.port = broker_port_;
    config.mqtt.reconnect_max_s = 1;  // the tests wait for reconnects
    if (change) change(config.mqtt);
    ASSERT_TRUE(server::validate(config).ok()) << server::validate(config).error().message;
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
    brokers_.clear();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  testing::MosquittoBroker& start_broker(const std::string& settings = "allow_anonymous true\n") {
    brokers_.push_back(std::make_unique<testing::MosquittoBroker>(broker_binary_, dir_, broker_port_, settings));
    EXPECT_TRUE(brokers_.back()->wait_listening())
        << "mosquitto did not listen on 127.0.0.1:" << broker_port_ << "; its log: " << (dir_ / "mosquitto.log");
    return *brokers_.back();
  }

  std::unique_ptr<testing::MosquittoSubscriber> subscribe(int count, int timeout_s) {
    return std::make_unique<testing::MosquittoSubscriber>(sub_binary_, broker_port_, "vlp/#", count, timeout_s);
  }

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

  // Streams at 30 Hz until `done` or `limit`; every frame must be answered,
  // the slowest round trip noted in slowest_.
  void stream_until(RawRobot& robot, testing::RecordingStreamer& s, const std::function<bool()>& done,
                    Clock::duration limit) {
    const auto began = Clock::now();
    for (int i = 0; !done() && Clock::now() - began < limit; ++i) {
      const auto round_trip = s.stream_one(robot);
      ASSERT_TRUE(round_trip) << "frame " << i << " was not answered";
      slowest_ = std::max(slowest_, *round_trip);
      std::this_thread::sleep_until(began + i * 33ms);
    }
  }

  std::string metrics() const {
    auto m = testing::http_get(server_->http_port(), "/metrics");
    return m ? m->body() : std::string();
  }
  bool metric_is(const std::string& sample) const { return metrics().find(sample + "\n") != std::string::npos; }
  // The value of an unlabelled counter or gauge, -1 if absent.
  double metric(const std::string& name) const {
    const std::string text = metrics();
    const auto at = text.find("\n" + name + " ");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
  }

  std::string building() const { return recording_->meta.building; }

  const testing::TestCredential robots_ =
      testing::make_test_credential("robots", auth::Role::kRobot, recording_->meta.building);
  static std::filesystem::path* root_;
  static Recording* recording_;
  std::filesystem::path broker_binary_;
  std::filesystem::path sub_binary_;
  std::filesystem::path dir_;
  std::uint16_t broker_port_ = 0;
  std::vector<std::unique_ptr<testing::MosquittoBroker>> brokers_;
  std::unique_ptr<server::Server> server_;
  Clock::duration slowest_{};
};

std::filesystem::path* MqttSystemTest::root_ = nullptr;
Recording* MqttSystemTest::recording_ = nullptr;

// "<topic> <payload>" as mosquitto_sub -v prints it.
std::pair<std::string, json> split(const std::string& line) {
  const auto space = line.find(' ');
  if (space == std::string::npos) return {line, json()};
  return {line.substr(0, space), json::parse(line.substr(space + 1), nullptr, false)};
}

TEST_F(MqttSystemTest, PositionsArriveOnTheRobotsTopicWithTheFeedsFields) {
  start_broker();
  start_server([](server::MqttSettings& m) { m.rate_hz = 5.0; });
  // '/' and '+' in the id: one topic level all the same.
  auto robot = connect_robot("fleet/r+1");
  ASSERT_TRUE(robot);
  constexpr int kWanted = 8;
  auto sub = subscribe(kWanted, 30);
  testing::RecordingStreamer s(*recording_);
  const auto began = Clock::now();
  stream_until(*robot, s, [&] { return sub->done(); }, 30s);
  const std::vector<std::string> lines = sub->wait();
  const double streamed_s = std::chrono::duration<double>(Clock::now() - began).count();
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kWanted)) << "after " << streamed_s << " s";
  for (const std::string& line : lines) {
    const auto [topic, p] = split(line);
    EXPECT_EQ(topic, "vlp/" + building() + "/fleet%2Fr%2B1/pose");
    ASSERT_TRUE(p.is_object()) << line;
    EXPECT_EQ(p["version"], 1);
    EXPECT_EQ(p["type"], "position");
    EXPECT_EQ(p["building"], building());
    EXPECT_EQ(p["robot_id"], "fleet/r+1");
    EXPECT_TRUE(p["session_id"].is_string());
    EXPECT_TRUE(p["t_ns"].is_number_integer());
    EXPECT_TRUE(p["answered_unix_ns"].is_number_integer());
    EXPECT_TRUE(p["source"] == "vlp" || p["source"] == "odometry") << p["source"];
    EXPECT_TRUE(p["pose"]["x_m"].is_number());
    EXPECT_TRUE(p["pose"]["y_m"].is_number());
    EXPECT_TRUE(p["pose"]["z_m"].is_number());
    EXPECT_TRUE(p["pose"]["yaw_rad"].is_number());
    EXPECT_EQ(p["covariance"].size(), 36u);
    EXPECT_TRUE(p["led_ids"].is_array());
    EXPECT_EQ(p["map_version"], 1);
  }
  // At most the rate: 8 at 5 Hz take ~1.4 s at least (the first at once).
  const auto first = split(lines.front()).second["answered_unix_ns"].get<std::int64_t>();
  const auto last = split(lines.back()).second["answered_unix_ns"].get<std::int64_t>();
  EXPECT_GE(static_cast<double>(last - first) * 1e-9, (kWanted - 2) / 5.0) << "faster than rate_hz";
  EXPECT_LT(slowest_, kOnTime);
  EXPECT_TRUE(metric_is("vlp_mqtt_connected 1"));
  EXPECT_GE(metric("vlp_mqtt_published_total"), kWanted);
  EXPECT_TRUE(metric_is("vlp_mqtt_dropped_total{reason=\"queue_full\"} 0"));
}

TEST_F(MqttSystemTest, ABrokerDownAtStartIsPublishedToOnceItComesUp) {
  start_server();  // nobody listens on the broker's port: start-up does not wait for it
  auto robot = connect_robot("r1");
  ASSERT_TRUE(robot);
  testing::RecordingStreamer s(*recording_);
  stream_until(*robot, s, [] { return false; }, 2s);
  EXPECT_LT(slowest_, kOnTime) << "the robot waited for the broker";
  EXPECT_TRUE(metric_is("vlp_mqtt_connected 0"));
  EXPECT_GE(metric("vlp_mqtt_connect_failures_total"), 1);
  EXPECT_EQ(metric("vlp_mqtt_published_total"), 0);

  start_broker();
  auto sub = subscribe(3, 30);
  stream_until(*robot, s, [&] { return sub->done(); }, 30s);
  const std::vector<std::string> lines = sub->wait();
  ASSERT_EQ(lines.size(), 3u) << "nothing published after the broker came up";
  EXPECT_EQ(split(lines.front()).first, "vlp/" + building() + "/r1/pose");
  EXPECT_LT(slowest_, kOnTime);
  EXPECT_TRUE(metric_is("vlp_mqtt_connected 1"));
  EXPECT_EQ(metric("vlp_mqtt_connects_total"), 1);
}

TEST_F(MqttSystemTest, ABrokerKilledMidRunIsReconnectedWhileTheRobotIsAnswered) {
  testing::MosquittoBroker& first = start_broker();
  start_server();
  auto robot = connect_robot("r1");
  ASSERT_TRUE(robot);
  testing::RecordingStreamer s(*recording_);
  {
    auto sub = subscribe(3, 30);
    stream_until(*robot, s, [&] { return sub->done(); }, 30s);
    ASSERT_EQ(sub->wait().size(), 3u);
  }
  first.kill();
  stream_until(*robot, s, [] { return false; }, 2s);
  EXPECT_LT(slowest_, kOnTime) << "the robot waited while the broker was gone";
  EXPECT_TRUE(metric_is("vlp_mqtt_connected 0"));

  start_broker();
  auto sub = subscribe(3, 30);
  stream_until(*robot, s, [&] { return sub->done(); }, 30s);
  ASSERT_EQ(sub->wait().size(), 3u) << "nothing published after the broker came back";
  EXPECT_LT(slowest_, kOnTime);
  EXPECT_TRUE(metric_is("vlp_mqtt_connected 1"));
  EXPECT_EQ(metric("vlp_mqtt_connects_total"), 2);
  const std::string text = metrics();
  EXPECT_EQ(text.find("vlp_mqtt_dropped_total{reason=\"disconnected\"} 0\n"), std::string::npos)
      << "positions while the broker was gone are dropped and counted";
}

TEST_F(MqttSystemTest, ABrokerThatRefusesTheLoginIsRetriedWhileTheRobotIsAnswered) {
  start_broker("allow_anonymous false\n");  // and no password file: nobody may log in
  start_server();
  auto robot = connect_robot("r1");
  ASSERT_TRUE(robot);
  testing::RecordingStreamer s(*recording_);
  stream_until(*robot, s, [] { return false; }, 3500ms);
  EXPECT_LT(slowest_, kOnTime);
  EXPECT_TRUE(metric_is("vlp_mqtt_connected 0"));
  // At 1 s, 2 s (reconnect_max_s 1: 1 s apart) and 3 s.
  EXPECT_GE(metric("vlp_mqtt_connect_failures_total"), 2);
  EXPECT_EQ(metric("vlp_mqtt_connects_total"), 0);
}

}  // namespace
}  // namespace vlp
