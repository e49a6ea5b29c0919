#include "sim/trajectory.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace vlp::sim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Trajectory, HoldStaysPut) {
  auto t = TrajectoryBuilder(Pose2{1.0, 2.0, 0.0, 0.5}).hold(2.0).build();
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_NEAR(t->duration_s(), 2.0, 1e-9);
  const Pose2 p = t->pose_at(1.3);
  EXPECT_DOUBLE_EQ(p.x_m, 1.0);
  EXPECT_DOUBLE_EQ(p.y_m, 2.0);
  EXPECT_DOUBLE_EQ(p.yaw_rad, 0.5);
  EXPECT_EQ(t->twist_at(1.3).v_mps, 0.0);
}

TEST(Trajectory, DriveToReachesTheTargetAtRest) {
  auto t = TrajectoryBuilder(Pose2{0.0, 0.0, 0.0, 0.0}).drive_to(3.0, 4.0, 0.8, 1.0).hold(0.1).build();
  ASSERT_TRUE(t.ok()) << t.error().message;
  const Pose2 end = t->pose_at(t->duration_s());
  EXPECT_NEAR(end.x_m, 3.0, 1e-9);
  EXPECT_NEAR(end.y_m, 4.0, 1e-9);
  EXPECT_NEAR(end.yaw_rad, std::atan2(4.0, 3.0), 1e-9);
  // Peak speed respected (raised-cosine ramps) and never exceeded by much.
  double max_v = 0.0;
  for (double s = 0.0; s < t->duration_s(); s += 0.01) max_v = std::max(max_v, t->twist_at(s).v_mps);
  EXPECT_NEAR(max_v, 0.8, 0.01);
}

TEST(Trajectory, ArcTurnsAQuarterOnItsRadius) {
  // Straight at 0.5 m/s, then a left quarter turn of radius 1 m: the yaw
  // rate is eased in and out (0.3 s each), so the turn ends a few cm beyond
  // the ideal arc's end; yaw is exact and the middle runs on the radius.
  TrajectoryBuilder b(Pose2{0.0, 0.0, 0.0, 0.0});
  b.change_speed(0.5, 1.0);
  const Pose2 start = b.pose();
  const double arc_start_s = b.time_s();
  b.arc(kPi / 2, 1.0);
  const double arc_end_s = b.time_s();
  const Pose2 end = b.pose();
  EXPECT_NEAR(wrap_angle_rad(end.yaw_rad - start.yaw_rad), kPi / 2, 1e-9);
  EXPECT_NEAR(end.x_m - start.x_m, 1.0, 0.1);
  EXPECT_NEAR(end.y_m - start.y_m, 1.0, 0.1);
  auto t = b.change_speed(0.0, 1.0).build();
  ASSERT_TRUE(t.ok());
  const Twist mid = t->twist_at(0.5 * (arc_start_s + arc_end_s));
  EXPECT_NEAR(mid.v_mps / mid.w_radps, 1.0, 1e-3);  // rates rescaled to the exact angle
  // Quarter turn at 0.5 rad/s with 0.3 s ramps: pi/2 / 0.5 + 0.3 s.
  EXPECT_NEAR(arc_end_s - arc_start_s, kPi + 0.3, 0.01);
}

TEST(Trajectory, PoseBetweenStepsFollowsTheTwist) {
  auto t = TrajectoryBuilder(Pose2{}).change_speed(0.8, 0.5).straight(1.0).build();
  ASSERT_TRUE(t.ok());
  const double t0 = 0.6;
  const Pose2 a = t->pose_at(t0), b = t->pose_at(t0 + 0.0013);
  EXPECT_NEAR(b.x_m - a.x_m, 0.8 * 0.0013, 1e-9);
  EXPECT_NEAR(b.y_m, 0.0, 1e-12);
}

TEST(Trajectory, TurnToTakesTheShortWay) {
  TrajectoryBuilder b(Pose2{0.0, 0.0, 0.0, 3.0});
  b.turn_to(-3.0, 1.0);
  EXPECT_NEAR(b.pose().yaw_rad, -3.0, 1e-9);
  // 2 pi - 6 = 0.283 rad at up to 1 rad/s, raised-cosine ramps of 0.5 s: ~1 s, not 6.
  EXPECT_LT(b.time_s(), 1.5);
}

TEST(Trajectory, RejectsBadCommands) {
  EXPECT_FALSE(TrajectoryBuilder(Pose2{}).straight(1.0).build().ok());           // at rest
  EXPECT_FALSE(TrajectoryBuilder(Pose2{}).change_speed(10.0, 1.0).build().ok());  // too fast
  auto fast_turn = TrajectoryBuilder(Pose2{}).change_speed(0.8, 1.0).arc(1.0, 0.1).build();
  ASSERT_FALSE(fast_turn.ok());
  EXPECT_NE(fast_turn.error().message.find("0.1"), std::string::npos);
  EXPECT_FALSE(TrajectoryBuilder(Pose2{}).build().ok());  // empty
}

}  // namespace
}  // namespace vlp::sim
