#include "sim/sensor_streams.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vlp::sim {
namespace {

Trajectory drive() {
  TrajectoryBuilder b(Pose2{2.0, 1.0, 0.0, 0.5});
  b.change_speed(0.5, 1.0).straight(1.0).arc(1.5, 1.0).change_speed(0.0, 1.0).hold(0.5);
  auto t = b.build();
  EXPECT_TRUE(t.ok());
  return *t;
}

constexpr TimeNs kStartNs = 1'000'000'000;

TEST(SensorStreams, NoiselessYawAndOdomMatchTruth) {
  const Trajectory traj = drive();
  SensorNoiseParams p;  // all errors zero
  auto s = simulate_sensor_streams(traj, p, kStartNs, {}, false, 5);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_FALSE(s->yaw.empty());
  EXPECT_EQ(s->yaw.front().t_ns, kStartNs);
  for (const auto& y : s->yaw)
    EXPECT_NEAR(wrap_angle_rad(y.yaw_rad - traj.pose_at(ns_to_s(y.t_ns - kStartNs)).yaw_rad), 0.0, 1e-12);
  // Odometry starts at the identity and follows base_link relative to its start.
  const Pose2 start = traj.pose_at(0.0);
  for (const auto& o : s->odom) {
    const Pose2 rel = compose(inverse(start), traj.pose_at(ns_to_s(o.t_ns - kStartNs)));
    EXPECT_NEAR(o.x_m, rel.x_m, 1e-5);
    EXPECT_NEAR(o.y_m, rel.y_m, 1e-5);
    EXPECT_NEAR(wrap_angle_rad(o.yaw_rad - rel.yaw_rad), 0.0, 1e-6);
  }
  EXPECT_TRUE(s->slam.empty());
}

TEST(SensorStreams, OdometryDriftsWithScaleError) {
  const Trajectory traj = drive();
  SensorNoiseParams p;
  p.odom_speed_scale_error = 0.02;
  auto s = simulate_sensor_streams(traj, p, kStartNs, {}, false, 5);
  ASSERT_TRUE(s.ok());
  const Pose2 start = traj.pose_at(0.0);
  const auto& last = s->odom.back();
  const Pose2 rel = compose(inverse(start), traj.pose_at(ns_to_s(last.t_ns - kStartNs)));
  const double odom_dist = std::hypot(last.x_m, last.y_m), true_dist = std::hypot(rel.x_m, rel.y_m);
  EXPECT_NEAR(odom_dist / true_dist, 1.02, 0.002);
}

TEST(SensorStreams, YawNoiseHasItsSigma) {
  const Trajectory traj = drive();
  SensorNoiseParams p;
  p.yaw_noise_sigma_rad = 0.01;
  auto s = simulate_sensor_streams(traj, p, kStartNs, {}, false, 9);
  ASSERT_TRUE(s.ok());
  double sum2 = 0.0;
  for (const auto& y : s->yaw) {
    const double e = wrap_angle_rad(y.yaw_rad - traj.pose_at(ns_to_s(y.t_ns - kStartNs)).yaw_rad);
    sum2 += e * e;
  }
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(s->yaw.size())), 0.01, 0.0015);
}

TEST(SensorStreams, TruthIncludesFrameTimesInOrder) {
  const Trajectory traj = drive();
  const std::vector<TimeNs> frames{kStartNs + 333'333'333, kStartNs + 366'666'667};
  auto s = simulate_sensor_streams(traj, SensorNoiseParams{}, kStartNs, frames, true, 5);
  ASSERT_TRUE(s.ok());
  for (TimeNs f : frames)
    EXPECT_TRUE(std::any_of(s->truth.begin(), s->truth.end(), [&](const PoseRow& r) { return r.t_ns == f; }));
  for (std::size_t i = 1; i < s->truth.size(); ++i) EXPECT_LT(s->truth[i - 1].t_ns, s->truth[i].t_ns);
  EXPECT_FALSE(s->slam.empty());
}

TEST(SensorStreams, RejectsBadRates) {
  SensorNoiseParams p;
  p.yaw_rate_hz = 0.0;
  auto s = simulate_sensor_streams(drive(), p, kStartNs, {}, false, 1);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("yaw 0"), std::string::npos);
}

}  // namespace
}  // namespace vlp::sim
