// The server's survey bookkeeping without sockets: SlamPose checks, one
// building's survey (order across reconnects, superseded sessions, distance
// driven, the pose checks before the solver), the registry's rules (one
// robot and one rig per building, kMaxSurveys) and the admin answers for a
// survey that is not there or a finish that names no placement.
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/server_context.h"
#include "tests/core/solver_test_scene.h"
#include "server/survey_admin.h"
#include "server/survey_checks.h"
#include "server/survey_registry.h"
#include "server/survey_state.h"

namespace vlp::server {
namespace {

// The reference camera of the core's solver tests.
CameraModel camera() { return test::scene_camera(); }

v1::SlamPose slam_pose(std::int64_t t_ns, double x_m, double y_m = 0.0, double yaw_rad = 0.0) {
  v1::SlamPose p;
  p.set_t_ns(t_ns);
  p.set_x_m(x_m);
  p.set_y_m(y_m);
  p.set_yaw_rad(yaw_rad);
  return p;
}

SurveyOwner owner(const std::string& robot = "r1", const std::string& credential = "token") {
  return SurveyOwner::of_shared_token(robot, credential);
}

SurveyJoin joining(const std::string& building, const std::string& robot, std::uint64_t session,
                   const CameraModel& c = camera(), const std::string& credential = "token") {
  return SurveyJoin{building, owner(robot, credential), c, Mount{}, session};
}

std::shared_ptr<SurveyState> make_survey(const std::string& robot = "r1", SurveyEnvironment environment = {}) {
  auto s = SurveyState::create(SurveyState::Identity{1, "lab", owner(robot)}, camera(), Mount{}, environment);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return *s;
}

TEST(SlamPoseCheck, AcceptsAFinitePoseAndNamesTheBadField) {
  EXPECT_FALSE(check_slam_pose(slam_pose(1, 2.0, 3.0, 0.5)).has_value());
  const auto nan = check_slam_pose(slam_pose(7, std::numeric_limits<double>::quiet_NaN()));
  ASSERT_TRUE(nan.has_value());
  EXPECT_EQ(nan->code, v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_FALSE(nan->fatal);
  EXPECT_NE(nan->message.find("x_m"), std::string::npos) << nan->message;
  EXPECT_NE(nan->message.find("t_ns 7"), std::string::npos) << nan->message;
  const auto yaw = check_slam_pose(slam_pose(1, 0.0, 0.0, std::numeric_limits<double>::infinity()));
  ASSERT_TRUE(yaw.has_value());
  EXPECT_NE(yaw->message.find("yaw_rad"), std::string::npos) << yaw->message;
  const auto far = check_slam_pose(slam_pose(1, 0.0, 2 * kMaxSurveyCoordinateM));
  ASSERT_TRUE(far.has_value());
  EXPECT_NE(far->message.find("y_m"), std::string::npos) << far->message;
}

TEST(SurveyState, PosesMustGoForwardAcrossSessionsOfTheRobot) {
  auto survey = make_survey();
  survey->attach(1);
  ASSERT_TRUE(survey->add_slam_pose(1, 2'000'000'000, Pose2{0, 0, 0, 0}).ok());
  survey->detach(1);
  // The robot reconnects: the survey carries on, with the order it had.
  survey->attach(2);
  const Status back = survey->add_slam_pose(2, 1'000'000'000, Pose2{0, 0, 0, 0});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  EXPECT_NE(back.error().message.find("1000000000"), std::string::npos) << back.error().message;
  EXPECT_NE(back.error().message.find("2000000000"), std::string::npos) << back.error().message;
  EXPECT_TRUE(survey->add_slam_pose(2, 3'000'000'000, Pose2{1, 0, 0, 0}).ok());
  EXPECT_EQ(survey->progress().status.poses, 2u);
  EXPECT_TRUE(survey->progress().robot_connected);
}

TEST(SurveyState, ASupersededSessionIsRefused) {
  auto survey = make_survey();
  survey->attach(1);
  survey->attach(2);  // the robot reconnected before the server saw the old connection end
  const Status old = survey->add_slam_pose(1, 1, Pose2{});
  ASSERT_FALSE(old.ok());
  EXPECT_NE(old.error().message.find("newer session"), std::string::npos) << old.error().message;
  survey->detach(1);  // the old session's end does not detach the new one
  EXPECT_TRUE(survey->progress().robot_connected);
  EXPECT_TRUE(survey->add_frame(2, FrameObservation{5, {}, {}}).ok());
  EXPECT_EQ(survey->progress().status.frames, 1u);
  survey->end(SurveyState::Ending::kUploaded);
  const Status ended = survey->add_frame(2, FrameObservation{6, {}, {}});
  ASSERT_FALSE(ended.ok());
  EXPECT_NE(ended.error().message.find("finished and uploaded"), std::string::npos) << ended.error().message;
  survey->attach(3);  // an ended survey takes no new session either
  EXPECT_FALSE(survey->progress().robot_connected);
}

TEST(SurveyState, ADiscardedSurveyRefusesItsRobotAndSaysWhy) {
  auto survey = make_survey();
  survey->attach(1);
  ASSERT_TRUE(survey->add_slam_pose(1, 1, Pose2{}).ok());
  survey->end(SurveyState::Ending::kDiscarded);
  EXPECT_FALSE(survey->progress().robot_connected);
  const Status refused = survey->add_slam_pose(1, 2, Pose2{});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("discarded by an operator"), std::string::npos) << refused.error().message;
  EXPECT_EQ(survey->progress().status.poses, 1u) << "what it held stays readable for the reply";
}

TEST(SurveyState, DistanceDrivenIgnoresJitterAndCountsTheDrive) {
  auto survey = make_survey();
  survey->attach(1);
  std::int64_t t = 1;
  // Standing still with 2 cm of SLAM jitter for 10 s at 20 Hz.
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(survey->add_slam_pose(1, t++ * 50'000'000, Pose2{0.02 * (i % 2), 0, 0, 0}).ok());
  EXPECT_EQ(survey->progress().distance_driven_m, 0.0);
  // Then 10 m straight at 0.5 m/s.
  for (int i = 1; i <= 400; ++i) ASSERT_TRUE(survey->add_slam_pose(1, t++ * 50'000'000, Pose2{0.025 * i, 0, 0, 0}).ok());
  EXPECT_NEAR(survey->progress().distance_driven_m, 10.0, kDistanceStepM);
}

TEST(SurveyState, FinishNamesMissingAndTooFewPosesBeforeSolving) {
  calibration::SurveyOptions options;
  options.building = "lab";
  options.led_diameter_m = 0.15;
  auto survey = make_survey();
  survey->attach(1);
  ASSERT_TRUE(survey->add_frame(1, FrameObservation{1'000, {}, {}}).ok());
  const auto none = survey->finish(options);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, ErrorCode::kNotFound);
  EXPECT_NE(none.error().message.find("no SLAM poses"), std::string::npos) << none.error().message;
  ASSERT_TRUE(survey->add_slam_pose(1, 1'000, Pose2{}).ok());
  const auto one = survey->finish(options);
  ASSERT_FALSE(one.ok());
  EXPECT_NE(one.error().message.find("at least 2"), std::string::npos) << one.error().message;
}

TEST(SurveyRegistry, OneRobotAndOneRigPerBuildingUpToTheLimit) {
  std::atomic<std::uint64_t> open{0};
  SurveyRegistry registry({}, &open);
  auto first = registry.join(joining("lab", "r1", 1));
  ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(first));
  EXPECT_EQ(open.load(), 1u);
  auto again = registry.join(joining("lab", "r1", 2));
  ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(again));
  EXPECT_EQ(std::get<0>(again), std::get<0>(first)) << "a reconnect joins the same survey";

  auto other = registry.join(joining("lab", "r2", 3));
  ASSERT_TRUE(std::holds_alternative<Refusal>(other));
  EXPECT_EQ(std::get<Refusal>(other).code, v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_NE(std::get<Refusal>(other).message.find("'r1'"), std::string::npos) << std::get<Refusal>(other).message;
  EXPECT_TRUE(std::get<Refusal>(other).fatal);

  CameraModel wider = camera();
  wider.fx_px = wider.fy_px = 1500.0;
  auto rig = registry.join(joining("lab", "r1", 4, wider));
  ASSERT_TRUE(std::holds_alternative<Refusal>(rig));
  EXPECT_EQ(std::get<Refusal>(rig).code, v1::RESULT_CODE_INVALID_CAMERA);

  for (std::size_t i = 1; i < kMaxSurveys; ++i) {
    ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(
        registry.join(joining("b" + std::to_string(i), "r1", 10 + i))));
  }
  auto full = registry.join(joining("one-too-many", "r1", 99));
  ASSERT_TRUE(std::holds_alternative<Refusal>(full));
  EXPECT_NE(std::get<Refusal>(full).message.find(std::to_string(kMaxSurveys)), std::string::npos);

  registry.end(std::get<0>(first), SurveyState::Ending::kUploaded);
  EXPECT_EQ(registry.find("lab"), nullptr);
  EXPECT_EQ(open.load(), kMaxSurveys - 1);
  auto fresh = registry.join(joining("lab", "r2", 100));
  ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(fresh)) << "after finishing, anyone may survey";
}

class SurveyAdminTest : public ::testing::Test {
 protected:
  SurveyAdminTest() : context(ServerConfig{}, nullptr, nullptr, 1) {}
  static Principal credential(auth::Role role, const std::string& name, const std::string& key_id) {
    return Principal{Principal::Kind::kCredential, auth::Grant{role, role == auth::Role::kServerAdmin ? "" : "lab"},
                     name, key_id};
  }
  ServerContext context;
  const Principal admin = credential(auth::Role::kServerAdmin, "admin", "00000000000000aa");
};

TEST_F(SurveyAdminTest, NoSurveyIsNamed) {
  v1::AdminReply status;
  v1::SurveyStatusGet get;
  get.set_building("nowhere");
  answer_survey_status(get, context, status);
  EXPECT_EQ(status.result(), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_NE(status.message().find("no survey of building 'nowhere'"), std::string::npos) << status.message();

  v1::AdminReply finished;
  v1::SurveyFinish finish;
  finish.set_building("nowhere");
  finish.set_led_diameter_m(0.15);
  answer_survey_finish(finish, admin, context, finished);
  EXPECT_EQ(finished.result(), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_NE(finished.message().find("no survey of building 'nowhere'"), std::string::npos) << finished.message();
}

TEST_F(SurveyAdminTest, FinishNeedsExactlyOnePlacement) {
  ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(
      context.surveys.join(joining("lab", "r1", 1))));
  v1::SurveyFinish finish;
  finish.set_building("lab");
  v1::AdminReply neither;
  answer_survey_finish(finish, admin, context, neither);
  EXPECT_EQ(neither.result(), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_NE(neither.message().find("exactly one of led_diameter_m and ceiling_height_m"), std::string::npos)
      << neither.message();
  finish.set_led_diameter_m(0.15);
  finish.set_ceiling_height_m(2.7);
  v1::AdminReply both;
  answer_survey_finish(finish, admin, context, both);
  EXPECT_EQ(both.result(), v1::RESULT_CODE_INVALID_VALUE);
  finish.set_ceiling_height_m(0.0);
  v1::AdminReply no_poses;
  answer_survey_finish(finish, admin, context, no_poses);
  EXPECT_EQ(no_poses.result(), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_NE(no_poses.message().find("no SLAM poses"), std::string::npos) << no_poses.message();
  EXPECT_NE(context.surveys.find("lab"), nullptr) << "a failed finish leaves the survey running";
}

// A survey belongs to the credential that started it: another surveyor of
// the building may not finish or discard it; its own and a server-admin may
// (here the finish then fails on the survey itself, which has no poses).
TEST_F(SurveyAdminTest, ASurveyorEndsOnlyTheSurveyItStarted) {
  SurveyJoin join = joining("lab", "r1", 1);
  join.owner = SurveyOwner::of_credential("r1", "0123456789abcdef");
  ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(context.surveys.join(join)));
  const Principal mine = credential(auth::Role::kSurveyor, "lab-survey", "0123456789abcdef");
  const Principal other = credential(auth::Role::kSurveyor, "lab-survey-2", "fedcba9876543210");
  v1::SurveyFinish finish;
  finish.set_building("lab");
  finish.set_led_diameter_m(0.15);
  v1::AdminReply refused;
  answer_survey_finish(finish, other, context, refused);
  EXPECT_EQ(refused.result(), v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_NE(refused.message().find("credential 'lab-survey-2' did not start the survey of 'lab'"), std::string::npos)
      << refused.message();
  v1::SurveyDiscard discard;
  discard.set_building("lab");
  v1::AdminReply not_discarded;
  answer_survey_discard(discard, other, context, not_discarded);
  EXPECT_EQ(not_discarded.result(), v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_NE(context.surveys.find("lab"), nullptr) << "the survey goes on";
  for (const Principal* who : {&mine, &admin}) {
    v1::AdminReply tried;
    answer_survey_finish(finish, *who, context, tried);
    EXPECT_EQ(tried.result(), v1::RESULT_CODE_INVALID_VALUE) << who->name;
    EXPECT_NE(tried.message().find("no SLAM poses"), std::string::npos) << tried.message();
  }
}

}  // namespace
}  // namespace vlp::server
