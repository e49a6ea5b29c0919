// The HTTP side of a real server on 127.0.0.1 port 0 (issue 14): every
// endpoint answered with what the robot port did meanwhile, /metrics checked
// by promtool, and the bad requests an operator's network will see: unknown
// paths, wrong methods, missing and wrong tokens, garbage, oversized bodies
// and headers, a client that sends its headers a byte at a time. After each
// case a robot is still answered. Deadlines are shrunk through the config,
// margins generous; nothing asserts speed.
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "proto/conversions.h"
#include "server/http_request.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/core/solver_test_scene.h"
#include "tests/system/gate.h"
#include "tests/system/http_client.h"
#include "tests/system/raw_robot.h"
#include "tests/system/simulated_run.h"
#include "tests/system/test_credentials.h"
#include "vlp/v1/admin.pb.h"
#include "vlp/v1/robot.pb.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using proto::MessageType;
using testing::Gate;
using testing::HttpAnswer;
using testing::HttpClient;
using testing::RawRobot;
using Clock = std::chrono::steady_clock;
namespace http = boost::beast::http;

constexpr const char* kBootstrapToken = "http-system-bootstrap-admin";  // makes credentials only

constexpr std::uint32_t kRequestTimeoutMs = 700;

class HttpSystemTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::temp_dir("vlp-http-", "system");
    auto store = storage::MapStore::open(dir_ / "maps.db");
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE((*store)->put_map(LedMap{"lab", {test::scene_led(1, 1.0, 1.0), test::scene_led(2, 3.0, 1.0)}}).ok());
    for (const testing::TestCredential* c : {&reader_, &robots_, &surveyor_, &operator_}) {
      testing::store_credential(**store, *c);
    }
    server::ServerConfig config;
    // Plain TCP, chosen explicitly: these cases are about the wire protocol;
    // TLS has its own (tls_system_test.cpp).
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
    config.http_request_timeout_ms = kRequestTimeoutMs;
    config.credential_throttle.first_delay_ms = 20;
    config.credential_throttle.max_delay_ms = 100;
    config.admin_threads = 1;  // the draining case holds it
    std::shared_ptr<storage::MapStore> shared = std::move(*store);
    server_ = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(shared),
                                               std::make_shared<server::StoreCredentialSource>(shared));
    server_->context().hooks.before_survey_solve = [this] { solver_.arrive_and_wait(30s); };
    ASSERT_TRUE(server_->start().ok());
    robot_ = connect("r1");
    ASSERT_TRUE(robot_);
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(answered(*robot_));
  }
  void TearDown() override {
    solver_.open();
    if (robot_) {
      EXPECT_TRUE(answered(*robot_)) << "the robot is still served after the HTTP case";
    }
    robot_.reset();
    if (server_) {
      server_->request_stop();
      server_->wait();
    }
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  std::unique_ptr<RawRobot> connect(const std::string& robot_id) {
    auto r = std::make_unique<RawRobot>(server_->port());
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id(robot_id);
    h.set_building("lab");
    h.set_credentials(robots_.token);
    *h.mutable_camera() = proto::ToProto(test::scene_camera());
    *h.mutable_mount() = proto::ToProto(Mount{});
    EXPECT_TRUE(r->send(MessageType::kHello, h));
    auto welcome = r->next<v1::HelloReply>(MessageType::kHelloReply);
    EXPECT_TRUE(welcome && welcome->result() == v1::RESULT_CODE_OK) << (welcome ? welcome->message() : "no reply");
    return welcome && welcome->result() == v1::RESULT_CODE_OK ? std::move(r) : nullptr;
  }

  // One frame without light between two yaw samples: answered NoFix.
  bool answered(RawRobot& robot) {
    const std::int64_t t = 1'000'000'000 + static_cast<std::int64_t>(next_frame_) * 100'000'000;
    v1::Yaw before;
    before.set_t_ns(t - 1'000'000);
    before.set_yaw_rad(0.1);
    v1::Yaw after = before;
    after.set_t_ns(t + 40'000'000);
    v1::Frame f;
    f.set_frame_id(next_frame_++);
    f.set_t_ns(t);
    f.set_sensor_width_px(static_cast<std::uint32_t>(test::scene_camera().width_px));
    f.set_sensor_height_px(static_cast<std::uint32_t>(test::scene_camera().height_px));
    if (!robot.send(MessageType::kYaw, before) || !robot.send(MessageType::kYaw, after) ||
        !robot.send(MessageType::kFrame, f)) {
      return false;
    }
    return robot.next<v1::NoFix>(MessageType::kNoFix).has_value();
  }

  // With the read-only credential of every building by default.
  std::optional<HttpAnswer> get(std::string_view target) { return get(target, reader_.token); }
  std::optional<HttpAnswer> get(std::string_view target, std::string_view token) {
    return testing::http_get(server_->http_port(), target, token);
  }
  static json json_of(const HttpAnswer& a) { return json::parse(a.body()); }
  static void expect_json_error(const std::optional<HttpAnswer>& a, unsigned status) {
    ASSERT_TRUE(a) << "no answer";
    EXPECT_EQ(a->status, status) << a->body();
    EXPECT_EQ(a->header(http::field::content_type), "application/json");
    const json doc = json::parse(a->body(), nullptr, false);
    ASSERT_FALSE(doc.is_discarded()) << a->body();
    EXPECT_EQ(doc["error"]["code"], status) << a->body();
    EXPECT_TRUE(doc["error"]["message"].is_string()) << a->body();
  }

  // Made as `vlp-admin credentials make` would, stored before the server starts.
  const testing::TestCredential reader_ = testing::make_test_credential("reader", auth::Role::kReadOnly, "");
  const testing::TestCredential robots_ = testing::make_test_credential("lab-robots", auth::Role::kRobot, "lab");
  const testing::TestCredential surveyor_ =
      testing::make_test_credential("new-hall-surveyor", auth::Role::kSurveyor, "new-hall");
  const testing::TestCredential operator_ = testing::make_test_credential("operator", auth::Role::kServerAdmin, "");
  std::filesystem::path dir_;
  Gate solver_;
  std::unique_ptr<server::Server> server_;
  std::unique_ptr<RawRobot> robot_;
  std::uint64_t next_frame_ = 1;
};

TEST_F(HttpSystemTest, EveryEndpointAnswersWithWhatTheRobotPortDid) {
  auto health = get("/healthz", "");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200u);
  EXPECT_EQ(json_of(*health)["status"], "ok");

  auto ready = get("/readyz", "");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200u) << ready->body();
  EXPECT_EQ(json_of(*ready)["status"], "ready");

  auto buildings = get("/api/v1/buildings");
  ASSERT_TRUE(buildings);
  ASSERT_EQ(buildings->status, 200u) << buildings->body();
  const json b = json_of(*buildings);
  ASSERT_EQ(b["buildings"].size(), 1u);
  EXPECT_EQ(b["buildings"][0]["building"], "lab");
  EXPECT_EQ(b["buildings"][0]["led_count"], 2);
  EXPECT_EQ(b["buildings"][0]["robots_connected"], 1);

  auto map = get("/api/v1/buildings/lab/map");
  ASSERT_TRUE(map);
  ASSERT_EQ(map->status, 200u) << map->body();
  const json m = json_of(*map);
  EXPECT_EQ(m["map_version"], 1);
  ASSERT_EQ(m["leds"].size(), 2u);
  EXPECT_EQ(m["leds"][1]["id"], 2);
  EXPECT_DOUBLE_EQ(m["leds"][1]["x"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(m["leds"][1]["frequency_hz"].get<double>(), test::scene_led(2, 0, 0).frequency_hz);

  auto sessions = get("/api/v1/sessions");
  ASSERT_TRUE(sessions);
  ASSERT_EQ(sessions->status, 200u) << sessions->body();
  const json s = json_of(*sessions);
  ASSERT_EQ(s["sessions"].size(), 1u);
  const json& session = s["sessions"][0];
  EXPECT_EQ(session["robot_id"], "r1");
  EXPECT_EQ(session["building"], "lab");
  EXPECT_EQ(session["mode"], "positioning");
  EXPECT_EQ(session["frames_received"], 3);
  EXPECT_EQ(session["no_fixes"], 3);
  EXPECT_EQ(session["vlp_fixes"], 0);
  EXPECT_DOUBLE_EQ(session["fix_rate"].get<double>(), 0.0);
  EXPECT_GT(session["connected_unix_ns"].get<std::int64_t>(), 0);

  auto robots = get("/api/v1/buildings/lab/robots");
  ASSERT_TRUE(robots);
  ASSERT_EQ(robots->status, 200u) << robots->body();
  const json r = json_of(*robots);
  EXPECT_EQ(r["frame_id"], "map");
  ASSERT_EQ(r["robots"].size(), 1u);
  EXPECT_EQ(r["robots"][0]["robot_id"], "r1");
  EXPECT_EQ(r["robots"][0]["session_open"], true);
  EXPECT_TRUE(r["robots"][0]["position"].is_null()) << "no fix yet";

  // A session that ends stays on the board, closed.
  robot_.reset();
  for (int i = 0; i < 100; ++i) {
    auto after = get("/api/v1/buildings/lab/robots");
    ASSERT_TRUE(after);
    if (json_of(*after)["robots"][0]["session_open"] == false) break;
    std::this_thread::sleep_for(20ms);
  }
  auto after = get("/api/v1/buildings/lab/robots");
  ASSERT_TRUE(after);
  EXPECT_EQ(json_of(*after)["robots"][0]["session_open"], false);
  EXPECT_EQ(json_of(*get("/api/v1/sessions"))["sessions"].size(), 0u);
  robot_ = connect("r2");
}

TEST_F(HttpSystemTest, MetricsPassPromtoolAndCountPerBuilding) {
  auto metrics = get("/metrics", "");
  ASSERT_TRUE(metrics);
  ASSERT_EQ(metrics->status, 200u);
  EXPECT_EQ(metrics->header(http::field::content_type), "text/plain; version=0.0.4; charset=utf-8");
  const std::string& text = metrics->body();
  for (const char* expected :
       {"vlp_building_no_fix_total{building=\"lab\"} 3\n", "vlp_building_positions_total{building=\"lab\"} 0\n",
        "vlp_no_fix_total{reason=\"no_light\"} 3\n", "vlp_errors_sent_total{code=\"bad_magic\"} 0\n",
        "process_cpu_seconds_total ", "process_resident_memory_bytes ", "process_open_fds ", "process_max_fds ",
        "process_start_time_seconds ", "vlp_build_info{version=\"0.1.0\",git=\""}) {
    EXPECT_NE(text.find(expected), std::string::npos) << "missing " << expected;
  }
  const std::filesystem::path file = dir_ / "metrics.txt";
  std::ofstream(file) << text;
  const std::string command =
      "promtool check metrics < '" + file.string() + "' > '" + (dir_ / "promtool.txt").string() + "' 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream report(dir_ / "promtool.txt");
  const std::string said((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  ASSERT_NE(WEXITSTATUS(status), 127) << "promtool not found: deploy/install-deps.sh installs Debian's prometheus";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "promtool check metrics:\n" << said;
  EXPECT_TRUE(said.empty()) << said;
}

TEST_F(HttpSystemTest, UnknownPathsWrongMethodsAndTokensAreJsonErrors) {
  expect_json_error(get("/nothing/here"), 404);
  expect_json_error(get("/api/v1/buildings/elsewhere/map"), 404);
  expect_json_error(get("/api/v1/buildings/elsewhere/robots"), 404);
  {
    HttpClient client(server_->http_port());
    ASSERT_TRUE(client.send_get("/api/v1/buildings", reader_.token, "DELETE"));
    auto a = client.read();
    expect_json_error(a, 405);
    EXPECT_EQ(a->header(http::field::allow), "GET, HEAD");
  }
  auto missing = get("/api/v1/sessions", "");
  expect_json_error(missing, 401);
  EXPECT_EQ(missing->header(http::field::www_authenticate), "Bearer realm=\"vlp\"");
  expect_json_error(get("/api/v1/sessions", "not-the-token"), 401);
  {
    HttpClient client(server_->http_port());
    ASSERT_TRUE(client.send("GET /api/v1/sessions HTTP/1.1\r\nHost: h\r\nAuthorization: Basic YTpi\r\n\r\n"));
    expect_json_error(client.read(), 401);
  }
  // The operational endpoints need no token, and ignore one.
  auto metrics = get("/metrics", "whatever");
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->status, 200u);
}

TEST_F(HttpSystemTest, GarbageOversizedBodiesAndHeadersAreRefusedAndClosed) {
  {
    HttpClient client(server_->http_port());
    ASSERT_TRUE(client.send("\x16\x03\x01\x02\x01\xfc\x03\x03 not http\r\n\r\n"));
    expect_json_error(client.read(), 400);
    EXPECT_TRUE(client.wait_closed(3s));
  }
  {
    HttpClient client(server_->http_port());
    ASSERT_TRUE(client.send("POST /api/v1/sessions HTTP/1.1\r\nHost: h\r\nContent-Length: 1000000\r\n\r\n"));
    expect_json_error(client.read(), 413);
    EXPECT_TRUE(client.wait_closed(3s));
  }
  {
    HttpClient client(server_->http_port());
    const std::string padding(2 * server::kMaxHttpHeaderBytes, 'x');
    // Written whole before the answer is read: the answer must survive the
    // bytes the server never read (no reset before the client reads it).
    ASSERT_TRUE(client.send("GET /metrics HTTP/1.1\r\nHost: h\r\nX-Padding: " + padding + "\r\n\r\n"));
    expect_json_error(client.read(), 431);
    EXPECT_TRUE(client.wait_closed(3s));
  }
}

TEST_F(HttpSystemTest, AClientSendingItsHeadersSlowlyIsClosedAtTheDeadline) {
  HttpClient slow(server_->http_port());
  ASSERT_TRUE(slow.connected());
  const auto started = Clock::now();
  const std::string request =
      "GET /metrics HTTP/1.1\r\nHost: 127.0.0.1\r\nUser-Agent: " + std::string(60, 's') + "\r\n\r\n";
  bool closed = false;
  // One byte every 50 ms: the whole request would take ~5 s.
  for (char c : request) {
    if (!slow.send(std::string_view(&c, 1)) || slow.wait_closed(50ms)) {
      closed = true;
      break;
    }
    EXPECT_TRUE(answered(*robot_)) << "a robot is answered while the slow client trickles";
  }
  const auto held = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - started);
  EXPECT_TRUE(closed) << "the trickling client was served or kept for " << held.count() << " ms";
  EXPECT_GE(held.count(), kRequestTimeoutMs - 100) << "closed before its deadline";
  EXPECT_LE(held.count(), kRequestTimeoutMs + 2000) << "the deadline was extended by the bytes arriving";
  // The next client is served as usual.
  auto health = get("/healthz", "");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200u);
}

TEST_F(HttpSystemTest, KeepAliveAndHeadOnOneConnection) {
  HttpClient client(server_->http_port());
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(client.send_get("/api/v1/buildings", reader_.token));
    auto a = client.read();
    ASSERT_TRUE(a) << "request " << i;
    EXPECT_EQ(a->status, 200u);
  }
  ASSERT_TRUE(client.send_get("/metrics", {}, "HEAD"));
  auto head = client.read(10s, /*head=*/true);
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200u);
  EXPECT_TRUE(head->body().empty());
  EXPECT_GT(std::stoul(head->header(http::field::content_length)), 1000u) << "the GET's length";
  ASSERT_TRUE(client.send_get("/healthz", {}, "GET", "Connection: close\r\n"));
  auto last = client.read();
  ASSERT_TRUE(last);
  EXPECT_EQ(last->status, 200u);
  EXPECT_TRUE(client.wait_closed(3s)) << "Connection: close is honoured";
}

TEST_F(HttpSystemTest, ReadyzSaysDrainingWhileTheServerShutsDown) {
  // A survey session whose pipeline cannot finish while the only admin
  // thread is held in the survey solver keeps the shutdown draining for
  // shutdown_grace_ms: long enough to ask /readyz.
  auto surveyor = std::make_unique<RawRobot>(server_->port());
  v1::Hello h;
  h.set_protocol_version(proto::kProtocolVersion);
  h.set_robot_id("surveyor");
  h.set_building("new-hall");
  h.set_credentials(surveyor_.token);
  h.set_mode(v1::SESSION_MODE_SURVEY);
  *h.mutable_camera() = proto::ToProto(test::scene_camera());
  *h.mutable_mount() = proto::ToProto(Mount{});
  ASSERT_TRUE(surveyor->send(MessageType::kHello, h));
  auto welcome = surveyor->next<v1::HelloReply>(MessageType::kHelloReply);
  ASSERT_TRUE(welcome && welcome->result() == v1::RESULT_CODE_OK);
  for (int i = 0; i < 3; ++i) {
    v1::SlamPose p;
    p.set_t_ns((i + 1) * 100'000'000);
    p.set_x_m(0.1 * i);
    ASSERT_TRUE(surveyor->send(MessageType::kSlamPose, p));
  }
  // The poses are added on the admin pool: a finish before them has nothing to solve.
  for (int i = 0; i < 500; ++i) {
    auto survey = server_->context().surveys.find("new-hall");
    if (survey && survey->progress().status.poses == 3) break;
    std::this_thread::sleep_for(10ms);
  }
  RawRobot admin(server_->port());
  v1::AdminRequest finish;
  finish.set_request_id(1);
  finish.set_credentials(operator_.token);
  finish.mutable_survey_finish()->set_building("new-hall");
  finish.mutable_survey_finish()->set_led_diameter_m(0.15);
  ASSERT_TRUE(admin.send(MessageType::kAdminRequest, finish));
  ASSERT_TRUE(solver_.wait_arrived(20s)) << "the finish never reached the solver";

  auto before = get("/readyz", "");
  ASSERT_TRUE(before);
  EXPECT_EQ(before->status, 200u);
  server_->request_stop();
  std::optional<HttpAnswer> draining;
  for (int i = 0; i < 100; ++i) {
    draining = get("/readyz", "");
    if (draining && draining->status == 503u) break;
    std::this_thread::sleep_for(10ms);
  }
  expect_json_error(draining, 503);
  EXPECT_EQ(json_of(*draining)["checks"]["draining"], true);
  auto health = get("/healthz", "");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200u) << "the process still serves";
  solver_.open();
  server_->wait();
  EXPECT_FALSE(get("/readyz", "")) << "after the shutdown the listener is closed";
  robot_.reset();
  server_.reset();
}

}  // namespace
}  // namespace vlp
