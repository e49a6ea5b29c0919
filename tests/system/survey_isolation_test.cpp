// Positioning keeps flowing while a survey is solved: the server library on
// 127.0.0.1 port 0 with ONE positioning worker and one admin thread; a
// `survey finish` is held inside the solver (ServerHooks::before_survey_solve)
// while a positioning robot streams frames, and every one of them must be
// answered before the solver is let go. With the solver on the positioning
// pool (as before the admin pool) the robot got nothing until the finish
// ended. The survey's own robot goes on feeding its survey meanwhile: the
// solver is held after the survey was copied, outside its lock (before, the
// solver ran under it and the survey's frames waited). The round trips are
// printed, not asserted.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "server/server.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/core/solver_test_scene.h"
#include "tests/system/gate.h"
#include "tests/system/raw_robot.h"
#include "tests/system/test_credentials.h"
#include "vlp/v1/admin.pb.h"
#include "vlp/v1/robot.pb.h"

namespace vlp {
namespace {

using proto::MessageType;
using vlp::testing::Gate;
using vlp::testing::make_test_credential;
using vlp::testing::RawRobot;
using vlp::testing::TestCredential;
using Clock = std::chrono::steady_clock;

constexpr const char* kAdminToken = "isolation-bootstrap-admin";
constexpr int kFramesWhileSolving = 40;

class SurveyIsolationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device random;
    dir_ = std::filesystem::temp_directory_path() /
           ("vlp-survey-isolation-" + std::to_string(::getpid()) + "-" + std::to_string(random()));
    std::filesystem::create_directories(dir_);
    auto store = storage::MapStore::open(dir_ / "maps.db");
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE((*store)->put_map(LedMap{"mapped", {Led{1, 2000.0, Eigen::Vector3d(1.0, 1.0, 2.7), 0.15}}}).ok());
    for (const TestCredential* c : {&surveyor_, &robot_, &admin_}) testing::store_credential(**store, *c);
    server::ServerConfig config;
    // Plain TCP, chosen explicitly: these cases are about the wire protocol;
    // TLS has its own (tls_system_test.cpp).
    config.transport = transport::Kind::kPlain;
    config.listen_address = "127.0.0.1";
    config.port = 0;
    config.data_dir = dir_.string();
    config.admin_token = kAdminToken;
    config.worker_threads = 1;  // one positioning worker: a solver on it would stop every robot
    config.admin_threads = 2;  // one holds the solver, the other takes the survey's input
    config.log_level = "warn";
    std::shared_ptr<storage::MapStore> shared = std::move(*store);
    server_ = std::make_unique<server::Server>(config, std::make_shared<server::StoreMapSource>(shared),
                                               std::make_shared<server::StoreCredentialSource>(shared));
    server_->context().hooks.before_survey_solve = [this] { gate_.arrive_and_wait(std::chrono::seconds(30)); };
    ASSERT_TRUE(server_->start().ok());
  }
  void TearDown() override {
    gate_.open();
    if (server_) {
      server_->request_stop();
      server_->wait();
    }
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  v1::Hello hello(const std::string& robot, const std::string& building, v1::SessionMode mode) {
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id(robot);
    h.set_building(building);
    h.set_credentials(mode == v1::SESSION_MODE_SURVEY ? surveyor_.token : robot_.token);
    *h.mutable_camera() = proto::ToProto(test::scene_camera());
    *h.mutable_mount() = proto::ToProto(Mount{});
    h.set_mode(mode);
    return h;
  }

  std::unique_ptr<RawRobot> connect(const std::string& robot, const std::string& building, v1::SessionMode mode) {
    auto r = std::make_unique<RawRobot>(server_->port());
    EXPECT_TRUE(r->send(MessageType::kHello, hello(robot, building, mode)));
    auto welcome = r->next<v1::HelloReply>(MessageType::kHelloReply);
    EXPECT_TRUE(welcome && welcome->result() == v1::RESULT_CODE_OK) << (welcome ? welcome->message() : "none");
    return r;
  }

  static v1::SlamPose pose(std::int64_t t_ns, double x_m) {
    v1::SlamPose p;
    p.set_t_ns(t_ns);
    p.set_x_m(x_m);
    return p;
  }

  // One positioning frame (no light, yaw around it): its answer's round trip.
  std::optional<std::chrono::microseconds> position_once(RawRobot& robot, std::uint64_t id) {
    const std::int64_t t = 1'000'000'000 + static_cast<std::int64_t>(id) * 100'000'000;
    v1::Yaw before;
    before.set_t_ns(t - 1'000'000);
    before.set_yaw_rad(0.1);
    v1::Yaw after = before;
    after.set_t_ns(t + 40'000'000);
    v1::Frame f;
    f.set_frame_id(id);
    f.set_t_ns(t);
    f.set_sensor_width_px(static_cast<std::uint32_t>(test::scene_camera().width_px));
    f.set_sensor_height_px(static_cast<std::uint32_t>(test::scene_camera().height_px));
    const auto sent = Clock::now();
    robot.send(MessageType::kYaw, before);
    robot.send(MessageType::kYaw, after);
    robot.send(MessageType::kFrame, f);
    for (;;) {
      auto r = robot.next_any();
      if (!r) return std::nullopt;
      if (r->type == MessageType::kNoFix || r->type == MessageType::kPosition) {
        return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - sent);
      }
    }
  }

  const TestCredential surveyor_ = make_test_credential("surveyor", auth::Role::kSurveyor, "svy");
  const TestCredential robot_ = make_test_credential("robot", auth::Role::kRobot, "mapped");
  const TestCredential admin_ = make_test_credential("admin", auth::Role::kServerAdmin, "");
  std::filesystem::path dir_;
  Gate gate_;
  std::unique_ptr<server::Server> server_;
};

TEST_F(SurveyIsolationTest, PositioningIsAnsweredWhileASurveyFinishSolves) {
  auto surveyor = connect("surveyor", "svy", v1::SESSION_MODE_SURVEY);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(surveyor->send(MessageType::kSlamPose, pose((i + 1) * 100'000'000, 0.1 * i)));
  auto positioning = connect("robot", "mapped", v1::SESSION_MODE_POSITIONING);
  std::vector<double> idle_ms;
  for (int i = 0; i < 10; ++i) {
    auto rtt = position_once(*positioning, 1 + i);
    ASSERT_TRUE(rtt.has_value());
    idle_ms.push_back(rtt->count() / 1e3);
  }
  // Wait until the poses are in (they are added on the admin pool).
  for (int i = 0; i < 200 && server_->context().surveys.find("svy")->progress().status.poses < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(server_->context().surveys.find("svy")->progress().status.poses, 5u);

  RawRobot admin(server_->port());
  v1::AdminRequest request;
  request.set_request_id(7);
  request.set_credentials(admin_.token);
  request.mutable_survey_finish()->set_building("svy");
  request.mutable_survey_finish()->set_led_diameter_m(0.15);
  ASSERT_TRUE(admin.send(MessageType::kAdminRequest, request));
  ASSERT_TRUE(gate_.wait_arrived(std::chrono::seconds(20))) << "the finish never reached the solver";

  // The solver is held: positioning goes on, and so does the survey's robot.
  std::vector<double> solving_ms;
  for (int i = 0; i < kFramesWhileSolving; ++i) {
    auto rtt = position_once(*positioning, 100 + i);
    ASSERT_TRUE(rtt.has_value()) << "frame " << i << " was not answered while the survey was being solved";
    solving_ms.push_back(rtt->count() / 1e3);
  }
  ASSERT_TRUE(surveyor->send(MessageType::kSlamPose, pose(10'000'000'000, 1.0)));
  for (int i = 0; i < 200 && server_->context().surveys.find("svy")->progress().status.poses < 6; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(server_->context().surveys.find("svy")->progress().status.poses, 6u)
      << "the survey took no input while its finish was solving";

  gate_.open();
  auto reply = admin.next<v1::AdminReply>(MessageType::kAdminReply);
  ASSERT_TRUE(reply.has_value()) << "the finish never answered";
  EXPECT_EQ(reply->request_id(), 7u);  // no lights: the solver says so; what matters is that it ran apart

  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::printf("positioning round trip, median: %.2f ms idle, %.2f ms while a survey finish was solving (%d frames)\n",
              median(idle_ms), median(solving_ms), kFramesWhileSolving);
}

}  // namespace
}  // namespace vlp
