// The memory budget of all surveys and the cap of each, without sockets: the
// budget's arithmetic, a survey refusing input over its cap or over the
// budget (kLimitExceeded, naming the config key) and keeping what it has,
// the bytes an ended survey gives back, a new survey refused SURVEY_FULL at
// the Hello while the budget is used up, and the survey's error mapped to
// the SURVEY_FULL refusal on the wire.
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/survey_budget.h"
#include "server/survey_registry.h"
#include "server/survey_state.h"
#include "tests/core/solver_test_scene.h"

namespace vlp::server {
namespace {

SurveyOwner owner(const std::string& robot = "r1") { return SurveyOwner::of_shared_token(robot, "token"); }

std::shared_ptr<SurveyState> make_survey(SurveyBudget& budget, const std::string& building = "lab") {
  auto s = SurveyState::create(SurveyState::Identity{1, building, owner()}, test::scene_camera(), Mount{},
                               SurveyEnvironment{&budget, {}});
  EXPECT_TRUE(s.ok()) << s.error().message;
  (*s)->attach(1);
  return *s;
}

FrameObservation frame_with_lights(TimeNs t_ns, std::size_t lights) {
  FrameObservation o;
  o.t_ns = t_ns;
  for (std::size_t i = 0; i < lights; ++i) {
    DecodedLight l;
    l.detection.kind = LightKind::kModulated;
    l.detection.u_px = 100.0 + static_cast<double>(i);
    l.detection.v_px = 200.0;
    l.detection.diameter_px = 30.0;
    l.detection.frequency_hz = 2000.0;
    l.exposure_t_ns = t_ns + 1000;
    o.lights.push_back(l);
  }
  return o;
}

TEST(SurveyBudget, ReservesWithinBothLimitsAndNamesTheOneItWouldPass) {
  SurveyBudget budget(1000, 600);
  EXPECT_TRUE(budget.reserve(0, 500).ok());
  EXPECT_EQ(budget.used_bytes(), 500u);
  const Status cap = budget.reserve(500, 200);  // 700 > 600 for one survey
  ASSERT_FALSE(cap.ok());
  EXPECT_EQ(cap.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(cap.error().message.find("survey_max_bytes"), std::string::npos) << cap.error().message;
  EXPECT_EQ(budget.used_bytes(), 500u) << "a refusal takes nothing";
  EXPECT_TRUE(budget.reserve(0, 450).ok());  // a second survey
  const Status total = budget.reserve(0, 100);  // 1050 > 1000 for all
  ASSERT_FALSE(total.ok());
  EXPECT_NE(total.error().message.find("survey_memory_budget_bytes"), std::string::npos) << total.error().message;
  budget.release(450);
  EXPECT_TRUE(budget.reserve(0, 100).ok());
  EXPECT_EQ(budget.used_bytes(), 600u);
}

TEST(SurveyBudget, ASurveyRefusesInputOverItsCapAndKeepsWhatItHas) {
  const std::uint64_t cap = 10 * kSurveyPoseBytes + survey_frame_bytes(3);
  SurveyBudget budget(1u << 20, cap);
  auto survey = make_survey(budget);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(survey->add_slam_pose(1, 1'000 + i, Pose2{}).ok());
  ASSERT_TRUE(survey->add_frame(1, frame_with_lights(5'000, 3)).ok());
  EXPECT_EQ(budget.used_bytes(), cap);
  const Status pose = survey->add_slam_pose(1, 9'000, Pose2{});
  ASSERT_FALSE(pose.ok());
  EXPECT_EQ(pose.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(pose.error().message.find("survey of 'lab'"), std::string::npos) << pose.error().message;
  const Status frame = survey->add_frame(1, frame_with_lights(6'000, 0));
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.error().code, ErrorCode::kLimitExceeded);
  const SurveyProgress p = survey->progress();
  EXPECT_EQ(p.status.poses, 10u);
  EXPECT_EQ(p.status.frames, 1u);
  EXPECT_EQ(p.status.detections, 3u);
  EXPECT_EQ(p.held_bytes, cap);
}

TEST(SurveyBudget, RefusedInputOfTheAccumulatorCostsNothing) {
  SurveyBudget budget(1u << 20, 1u << 20);
  auto survey = make_survey(budget);
  ASSERT_TRUE(survey->add_slam_pose(1, 2'000, Pose2{}).ok());
  const Status back = survey->add_slam_pose(1, 1'000, Pose2{});  // out of order
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  EXPECT_EQ(budget.used_bytes(), kSurveyPoseBytes);
}

TEST(SurveyBudget, AllSurveysShareOneBudgetAndAnEndedOneGivesItsBytesBack) {
  const std::uint64_t total = 6 * kSurveyPoseBytes;
  SurveyBudget budget(total, total);
  auto a = make_survey(budget, "a");
  auto b = make_survey(budget, "b");
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(a->add_slam_pose(1, 1'000 + i, Pose2{}).ok());
  ASSERT_TRUE(b->add_slam_pose(1, 1'000, Pose2{}).ok());
  ASSERT_TRUE(b->add_slam_pose(1, 1'001, Pose2{}).ok());
  const Status over = b->add_slam_pose(1, 1'002, Pose2{});
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.error().message.find("all surveys together"), std::string::npos) << over.error().message;
  a->end(SurveyState::Ending::kDiscarded);
  EXPECT_EQ(budget.used_bytes(), 2 * kSurveyPoseBytes);
  EXPECT_TRUE(b->add_slam_pose(1, 1'002, Pose2{}).ok());
  b.reset();  // dropped without end(): still given back
  EXPECT_EQ(budget.used_bytes(), 0u);
}

TEST(SurveyBudget, ANewSurveyIsRefusedSurveyFullWhileTheBudgetIsUsedUp) {
  SurveyBudget budget(2 * kSurveyPoseBytes, 2 * kSurveyPoseBytes);
  SurveyRegistry registry(SurveyEnvironment{&budget, {}});
  auto joined = registry.join(SurveyJoin{"a", owner(), test::scene_camera(), Mount{}, 1});
  ASSERT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(joined));
  auto& a = std::get<std::shared_ptr<SurveyState>>(joined);
  ASSERT_TRUE(a->add_slam_pose(1, 1, Pose2{}).ok());
  ASSERT_TRUE(a->add_slam_pose(1, 2, Pose2{}).ok());
  auto refused = registry.join(SurveyJoin{"b", owner("r2"), test::scene_camera(), Mount{}, 2});
  ASSERT_TRUE(std::holds_alternative<Refusal>(refused));
  EXPECT_EQ(std::get<Refusal>(refused).code, v1::RESULT_CODE_SURVEY_FULL);
  EXPECT_NE(std::get<Refusal>(refused).message.find("survey_memory_budget_bytes"), std::string::npos)
      << std::get<Refusal>(refused).message;
  registry.end(a, SurveyState::Ending::kDiscarded);
  EXPECT_TRUE(std::holds_alternative<std::shared_ptr<SurveyState>>(
      registry.join(SurveyJoin{"b", owner("r2"), test::scene_camera(), Mount{}, 3})));
}

}  // namespace
}  // namespace vlp::server
