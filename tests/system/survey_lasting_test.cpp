// Surveys that last, against the real vlp-server over loopback (port 0, a
// temporary data folder) with a raw protocol robot and `vlp-admin`:
//  - a survey survives a graceful restart (`survey status` says resumed),
//    its SLAM order holds across it, and it still belongs to the robot id and
//    credential that started it (another robot, or the same id with another
//    credential, is PERMISSION_DENIED, before and after the restart; another
//    surveyor credential of the building may not discard it, its own may);
//  - discard drops its checkpoint, so the next restart has no survey;
//  - a survey without input for survey_idle_timeout_s is closed and its
//    checkpoint dropped, while the server runs and across a restart;
//  - the per-survey cap and the budget of all surveys refuse input with
//    SURVEY_FULL naming the config key, and discarding a survey makes room
//    (a new survey while the budget is used up is refused at its Hello:
//    tests/server/survey_budget_test.cpp).
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "tests/admin/admin_processes.h"
#include "tests/core/solver_test_scene.h"
#include "tests/system/raw_robot.h"
#include "vlp/v1/robot.pb.h"

namespace vlp {
namespace {

namespace fs = std::filesystem;
using admin::testing::admin;
using admin::testing::AdminRun;
using admin::testing::plain_tcp;
using admin::testing::ServerProcess;
using admin::testing::table_value;
using admin::testing::TempDir;
using proto::MessageType;
using vlp::testing::RawRobot;

constexpr const char* kToken = "survey-lasting-bootstrap-admin";

class SurveyLastingTest : public ::testing::Test {
 protected:
  AdminRun run(const ServerProcess& server, std::vector<std::string> args) {
    return run_as(server, server.admin_credential(), std::move(args));
  }
  AdminRun run_as(const ServerProcess& server, const std::string& token, std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server.address(), "--token", token, "--timeout-s", "30"});
    return admin(scratch_.path(), std::move(args), {"VLP_PLAIN=1"});  // the RawRobots speak plain TCP
  }

  static v1::Hello hello(const std::string& robot, const std::string& building, const std::string& credential) {
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id(robot);
    h.set_building(building);
    h.set_credentials(credential);
    *h.mutable_camera() = proto::ToProto(test::scene_camera());
    *h.mutable_mount() = proto::ToProto(Mount{});
    h.set_mode(v1::SESSION_MODE_SURVEY);
    return h;
  }

  // The surveyor credential `name` of `building`, made with the bootstrap
  // token the first time it is asked for (the store keeps it across the
  // test's restarts).
  std::string surveyor(ServerProcess& server, const std::string& name, const std::string& building) {
    std::string& token = credentials_[name];
    if (token.empty()) token = server.make_credential("surveyor", building, name);
    EXPECT_FALSE(token.empty()) << server.last_make().err;
    return token;
  }

  // A survey robot past its Hello, or nullptr; the HelloReply in *reply.
  static std::unique_ptr<RawRobot> join(const ServerProcess& server, const std::string& robot,
                                        const std::string& building, const std::string& credential,
                                        v1::HelloReply* reply_out = nullptr) {
    auto r = std::make_unique<RawRobot>(server.port());
    EXPECT_TRUE(r->send(MessageType::kHello, hello(robot, building, credential)));
    auto reply = r->next<v1::HelloReply>(MessageType::kHelloReply);
    EXPECT_TRUE(reply.has_value());
    if (reply_out && reply) *reply_out = *reply;
    if (!reply || reply->result() != v1::RESULT_CODE_OK) return nullptr;
    return r;
  }

  static v1::SlamPose pose(std::int64_t t_ns, double x_m) {
    v1::SlamPose p;
    p.set_t_ns(t_ns);
    p.set_x_m(x_m);
    return p;
  }

  // Polls `survey status` until its SLAM poses read `want` (or 10 s pass).
  std::string poses_when(const ServerProcess& server, const std::string& building, const std::string& want) {
    std::string poses;
    for (int i = 0; i < 200 && poses != want; ++i) {
      poses = table_value(run(server, {"survey", "status", building}).out, "SLAM poses");
      if (poses != want) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return poses;
  }

  // Polls until the building has no survey (exit 4), up to `longest`.
  bool gone_within(const ServerProcess& server, const std::string& building, std::chrono::seconds longest) {
    const auto deadline = std::chrono::steady_clock::now() + longest;
    while (std::chrono::steady_clock::now() < deadline) {
      if (run(server, {"survey", "status", building}).code == 4) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  TempDir scratch_{"vlp-survey-lasting-"};
  std::map<std::string, std::string> credentials_;  // by name
  fs::path data_ = scratch_.path() / "data";
  // The servers' logs go to data_/server.log, one after the other.
  bool data_made_ = fs::create_directories(data_);
};

TEST_F(SurveyLastingTest, ASurveyOutlivesARestartAndBelongsToWhoStartedIt) {
  {
    ServerProcess server(data_, kToken, plain_tcp());
    ASSERT_GT(server.port(), 0);
    auto robot = join(server, "owner", "lab", surveyor(server, "credential-1", "lab"));
    ASSERT_TRUE(robot);
    for (int i = 1; i <= 3; ++i) ASSERT_TRUE(robot->send(MessageType::kSlamPose, pose(i * 1'000'000'000LL, i)));
    ASSERT_EQ(poses_when(server, "lab", "3"), "3");

    v1::HelloReply refused;
    EXPECT_FALSE(join(server, "squatter", "lab", surveyor(server, "credential-1", "lab"), &refused));
    EXPECT_EQ(refused.result(), v1::RESULT_CODE_PERMISSION_DENIED);
    EXPECT_NE(refused.message().find("belongs to robot 'owner'"), std::string::npos) << refused.message();
    EXPECT_FALSE(join(server, "owner", "lab", surveyor(server, "credential-2", "lab"), &refused));
    EXPECT_EQ(refused.result(), v1::RESULT_CODE_PERMISSION_DENIED);
    EXPECT_NE(refused.message().find("another credential"), std::string::npos) << refused.message();
  }  // SIGTERM: a graceful shutdown, whose last flush writes everything

  ServerProcess server(data_, kToken, plain_tcp());
  ASSERT_GT(server.port(), 0);
  const AdminRun status = run(server, {"survey", "status", "lab"});
  ASSERT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find("fed by robot 'owner' (not connected)"), std::string::npos) << status.out;
  EXPECT_EQ(table_value(status.out, "SLAM poses"), "3") << status.out;
  EXPECT_EQ(table_value(status.out, "resumed after a restart"), "yes") << status.out;

  v1::HelloReply refused;
  EXPECT_FALSE(join(server, "squatter", "lab", surveyor(server, "credential-1", "lab"), &refused))
      << "ownership survives the restart";
  EXPECT_EQ(refused.result(), v1::RESULT_CODE_PERMISSION_DENIED);

  v1::HelloReply welcome;
  auto robot = join(server, "owner", "lab", surveyor(server, "credential-1", "lab"), &welcome);
  ASSERT_TRUE(robot);
  EXPECT_NE(welcome.message().find("resumed after a server restart: 0 frames and 3 SLAM poses so far, the last pose "
                                   "at t_ns 3000000000"),
            std::string::npos)
      << welcome.message();
  ASSERT_TRUE(robot->send(MessageType::kSlamPose, pose(2'000'000'000, 0.0)));
  auto e = robot->next<v1::Error>(MessageType::kError);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER) << "the track's order holds across the restart";
  ASSERT_TRUE(robot->send(MessageType::kSlamPose, pose(4'000'000'000, 4.0)));
  EXPECT_EQ(poses_when(server, "lab", "4"), "4");

  // A surveyor ends only the survey its credential started.
  const AdminRun not_its_own = run_as(server, surveyor(server, "credential-2", "lab"), {"survey", "discard", "lab"});
  EXPECT_EQ(not_its_own.code, 4);
  EXPECT_NE(not_its_own.err.find("PERMISSION_DENIED"), std::string::npos) << not_its_own.err;
  EXPECT_NE(not_its_own.err.find("did not start the survey of 'lab'"), std::string::npos) << not_its_own.err;
  const AdminRun discarded = run_as(server, surveyor(server, "credential-1", "lab"), {"survey", "discard", "lab"});
  ASSERT_EQ(discarded.code, 0) << discarded.err;
  server.stop();
  ServerProcess after(data_, kToken, plain_tcp());
  ASSERT_GT(after.port(), 0);
  EXPECT_EQ(run(after, {"survey", "status", "lab"}).code, 4) << "a discarded survey does not come back";
}

TEST_F(SurveyLastingTest, AnIdleSurveyIsClosedAndItsCheckpointDropped) {
  {
    ServerProcess server(data_, kToken, plain_tcp({"--survey-idle-timeout-s", "1"}));
    ASSERT_GT(server.port(), 0);
    {
      auto robot = join(server, "r1", "lab", surveyor(server, "c", "lab"));
      ASSERT_TRUE(robot);
      ASSERT_TRUE(robot->send(MessageType::kSlamPose, pose(1'000'000'000, 0.0)));
      ASSERT_EQ(poses_when(server, "lab", "1"), "1");
    }  // the robot goes away and sends nothing more
    EXPECT_TRUE(gone_within(server, "lab", std::chrono::seconds(15)));
    // The building is free again: another robot may survey it.
    auto other = join(server, "r2", "lab", surveyor(server, "c", "lab"));
    EXPECT_TRUE(other);
  }
  // Idle while the server was down: closed at start-up, its checkpoint dropped.
  {
    ServerProcess server(data_, kToken, plain_tcp());  // r2's survey is checkpointed at the shutdown
    ASSERT_GT(server.port(), 0);
    EXPECT_EQ(run(server, {"survey", "status", "lab"}).code, 0) << "r2's survey is back";
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ServerProcess server(data_, kToken, plain_tcp({"--survey-idle-timeout-s", "1"}));
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(run(server, {"survey", "status", "lab"}).code, 4);
  server.stop();
  ServerProcess last(data_, kToken, plain_tcp());
  ASSERT_GT(last.port(), 0);
  EXPECT_EQ(run(last, {"survey", "status", "lab"}).code, 4) << "its checkpoint was dropped, not kept";
}

TEST_F(SurveyLastingTest, TheCapAndTheBudgetRefuseInputAsSurveyFull) {
  // 64 KiB per survey, 96 KiB for all: ~1600 poses for the first survey, ~800 for a second.
  ServerProcess server(data_, kToken, plain_tcp({"--survey-max-bytes", "65536", "--survey-memory-budget-bytes", "98304"}));
  ASSERT_GT(server.port(), 0);
  auto first = join(server, "r1", "lab", surveyor(server, "c", "lab"));
  ASSERT_TRUE(first);
  // In batches the pipeline's queue takes, each waited for.
  std::int64_t t = 0;
  const auto feed = [&](RawRobot& robot, const std::string& building, int count) {
    for (int i = 0; i < count; ++i) robot.send(MessageType::kSlamPose, pose(t += 10'000'000, 0.0));
    std::string last, now;
    for (int i = 0; i < 100; ++i) {  // until the count stops moving
      now = table_value(run(server, {"survey", "status", building}).out, "SLAM poses");
      if (now == last && !now.empty()) break;
      last = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return std::stoul(now);
  };
  std::size_t held = 0;
  for (int batch = 0; batch < 5; ++batch) held = feed(*first, "lab", 400);
  EXPECT_GT(held, 1000u);
  EXPECT_LT(held, 2000u) << "the cap did not hold";
  auto e = first->next<v1::Error>(MessageType::kError);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), v1::RESULT_CODE_SURVEY_FULL) << e->message();
  EXPECT_FALSE(e->fatal());
  EXPECT_NE(e->message().find("survey_max_bytes"), std::string::npos) << e->message();

  t = 0;
  auto second = join(server, "r2", "hall", surveyor(server, "c-hall", "hall"));
  ASSERT_TRUE(second);
  std::size_t hall = 0;
  for (int batch = 0; batch < 3; ++batch) hall = feed(*second, "hall", 400);
  EXPECT_LT(hall, held) << "the budget of all surveys did not hold";
  e = second->next<v1::Error>(MessageType::kError);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), v1::RESULT_CODE_SURVEY_FULL) << e->message();
  EXPECT_NE(e->message().find("survey_memory_budget_bytes"), std::string::npos) << e->message();

  // Discarding the first makes room.
  ASSERT_EQ(run(server, {"survey", "discard", "lab"}).code, 0);
  const std::size_t more = feed(*second, "hall", 100);
  EXPECT_EQ(more, hall + 100);
}

}  // namespace
}  // namespace vlp
