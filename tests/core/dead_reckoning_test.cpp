#include "core/dead_reckoning.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace vlp {
namespace {

constexpr TimeNs kMs = 1'000'000;

DeadReckoning make(DeadReckoningConfig c = {}) {
  auto d = DeadReckoning::create(c);
  EXPECT_TRUE(d.ok());
  return std::move(d).value();
}

PoseEstimate fix_at(TimeNs t, Pose2 pose, double sigma_xy = 0.01, double sigma_yaw = 0.01) {
  PoseEstimate f;
  f.t_ns = t;
  f.pose = pose;
  f.covariance = Covariance6::Identity() * kUnobservedVariance;
  f.covariance(0, 0) = f.covariance(1, 1) = sigma_xy * sigma_xy;
  f.covariance(2, 2) = 1e-4;
  f.covariance(5, 5) = sigma_yaw * sigma_yaw;
  return f;
}

// Straight line along odom +x at 0.5 m/s, sampled every 20 ms.
void drive_straight(DeadReckoning& d, int samples) {
  for (int i = 0; i < samples; ++i) {
    const double t = 0.02 * i;
    ASSERT_TRUE(d.add({i * 20 * kMs, Pose2{0.5 * t, 0.0, 0.0, 0.0}, 0.5, 0.0}));
  }
}

TEST(DeadReckoningTest, RejectsNonFiniteAndOutOfOrder) {
  auto d = make();
  ASSERT_TRUE(d.add({100 * kMs, Pose2{}, 0.0, 0.0}));
  Status nan = d.add({110 * kMs, Pose2{std::nan(""), 0, 0, 0}, 0.0, 0.0});
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.error().code, ErrorCode::kInvalidArgument);
  Status back = d.add({50 * kMs, Pose2{}, 0.0, 0.0});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  EXPECT_EQ(d.size(), 1u);
}

TEST(DeadReckoningTest, InterpolatesAndBoundsExtrapolation) {
  DeadReckoningConfig c;
  c.max_extrapolation_ns = 100 * kMs;
  auto d = make(c);
  drive_straight(d, 11);  // 0 .. 200 ms, x 0 .. 0.1 m
  auto mid = d.odom_pose_at(30 * kMs);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->x_m, 0.015, 1e-12);
  auto ahead = d.odom_pose_at(250 * kMs);  // constant speed past the end
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->x_m, 0.125, 1e-12);
  EXPECT_FALSE(d.odom_pose_at(301 * kMs));
  auto before = d.odom_pose_at(-1);
  ASSERT_FALSE(before);
  EXPECT_EQ(before.error().code, ErrorCode::kNotFound);
}

TEST(DeadReckoningTest, StraightLineCarriesFixInMapFrame) {
  auto d = make();
  drive_straight(d, 101);  // 2 s, 1 m
  // In the map the robot faces +y (odom frame is rotated by 90 degrees).
  const double half_pi = std::numbers::pi / 2;
  ASSERT_TRUE(d.set_fix(fix_at(400 * kMs, Pose2{3.0, 1.0, 0.2, half_pi})));
  auto p = d.predict(1400 * kMs);  // 0.5 m later
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->pose.x_m, 3.0, 1e-9);
  EXPECT_NEAR(p->pose.y_m, 1.5, 1e-9);
  EXPECT_NEAR(p->pose.z_m, 0.2, 1e-12);
  EXPECT_NEAR(p->pose.yaw_rad, half_pi, 1e-12);
  EXPECT_NEAR(p->distance_since_fix_m, 0.5, 1e-9);
  // Covariance: yaw uncertainty 0.01 rad over a 0.5 m lever arm moves x, plus
  // the documented random walk in distance.
  const DeadReckoningConfig c;
  const double walk = c.translation_sigma_per_sqrt_m * c.translation_sigma_per_sqrt_m * 0.5;
  EXPECT_NEAR(p->covariance(0, 0), 1e-4 + 0.25 * 1e-4 + walk, 1e-12);
  EXPECT_NEAR(p->covariance(1, 1), 1e-4 + walk, 1e-12);
  EXPECT_NEAR(p->covariance(5, 5), 1e-4 + c.yaw_sigma_per_sqrt_m * c.yaw_sigma_per_sqrt_m * 0.5, 1e-12);
  EXPECT_GT(p->covariance(0, 0), d.predict(900 * kMs)->covariance(0, 0));
}

TEST(DeadReckoningTest, CircleReturnsToStart) {
  auto d = make();
  // Circle of radius 1 m at 1 rad/s in odom, centred at (0, 1), 1 ms samples.
  const int n = static_cast<int>(2 * std::numbers::pi * 1000) + 2;
  for (int i = 0; i < n; ++i) {
    const double t = 0.001 * i;
    ASSERT_TRUE(d.add({i * kMs, Pose2{std::sin(t), 1.0 - std::cos(t), 0.0, t}, 1.0, 1.0}));
  }
  ASSERT_TRUE(d.set_fix(fix_at(0, Pose2{5.0, 5.0, 0.0, std::numbers::pi})));
  // Quarter turn: in odom (1, 1) facing +y; the map frame is rotated by pi.
  auto q = d.predict(s_to_ns(std::numbers::pi / 2));
  ASSERT_TRUE(q);
  EXPECT_NEAR(q->pose.x_m, 4.0, 1e-6);
  EXPECT_NEAR(q->pose.y_m, 4.0, 1e-6);
  EXPECT_NEAR(q->pose.yaw_rad, -std::numbers::pi / 2, 1e-6);
  EXPECT_NEAR(q->rotation_since_fix_rad, std::numbers::pi / 2, 1e-6);
  EXPECT_NEAR(q->distance_since_fix_m, std::numbers::pi / 2, 1e-5);
  auto full = d.predict(s_to_ns(2 * std::numbers::pi));
  ASSERT_TRUE(full);
  EXPECT_NEAR(full->pose.x_m, 5.0, 1e-6);
  EXPECT_NEAR(full->pose.y_m, 5.0, 1e-6);
  // Relative motion between two times on the circle: a chord seen from the start.
  auto rel = d.relative_motion(0, s_to_ns(std::numbers::pi / 2));
  ASSERT_TRUE(rel);
  EXPECT_NEAR(rel->x_m, 1.0, 1e-6);
  EXPECT_NEAR(rel->y_m, 1.0, 1e-6);
  EXPECT_NEAR(rel->yaw_rad, std::numbers::pi / 2, 1e-6);
  auto back = d.relative_motion(s_to_ns(std::numbers::pi / 2), 0);
  ASSERT_TRUE(back);
  const Pose2 id = compose(*rel, *back);
  EXPECT_NEAR(id.x_m, 0.0, 1e-9);
  EXPECT_NEAR(id.yaw_rad, 0.0, 1e-9);
}

TEST(DeadReckoningTest, FixSurvivesHistoryPruning) {
  DeadReckoningConfig c;
  c.max_history = 5;
  auto d = make(c);
  drive_straight(d, 3);
  ASSERT_TRUE(d.set_fix(fix_at(20 * kMs, Pose2{1.0, 0.0, 0.0, 0.0})));
  for (int i = 3; i < 50; ++i) ASSERT_TRUE(d.add({i * 20 * kMs, Pose2{0.01 * i, 0, 0, 0}, 0.5, 0.0}));
  EXPECT_EQ(d.size(), 5u);
  auto p = d.predict(49 * 20 * kMs);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->pose.x_m, 1.0 + 0.49 - 0.01, 1e-9);
}

TEST(DeadReckoningTest, PredictWithoutFixOrOdomFails) {
  auto d = make();
  EXPECT_FALSE(d.predict(0));
  EXPECT_FALSE(d.set_fix(fix_at(0, Pose2{})));  // no odometry at that time
}

}  // namespace
}  // namespace vlp
