// Mount self-calibration against analytic truth: observations made exactly
// with a tilted camera (and disc sizes off by a known scale), solved the way
// RobotLocalizer solves them with the mount as configured and corrected so
// far, must teach the estimator the tilt and the scale.
#include "core/mount_calibration.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/multi_led_solver.h"
#include "core/single_led_solver.h"
#include "tests/core/paper_camera.h"

namespace vlp {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

CameraModel camera() { return test::paper_camera(); }
Mount configured() { return test::paper_mount(); }

std::vector<Led> leds() {
  return {Led{1, 1565.4, Eigen::Vector3d(1.20, 1.35, 2.73), 0.15}, Led{2, 2500.0, Eigen::Vector3d(2.20, 1.35, 2.73), 0.15}};
}

struct World {
  Mount truth;          // the mount the images were taken with
  double scale = 1.0;   // true diameters are measured this much too large
};

// One LED seen exactly from `pose` (nullopt if off the sensor).
std::optional<LedObservation> observe(const World& w, const Pose2& pose, const Led& led) {
  const auto p = predict_observation(camera(), w.truth, pose, led);
  if (!p || p->centre_px.x() < 80 || p->centre_px.y() < 80 || p->centre_px.x() > 1968 || p->centre_px.y() > 1456)
    return std::nullopt;
  LedObservation o;
  o.led = led;
  o.u_px = p->centre_px.x();
  o.v_px = p->centre_px.y();
  o.diameter_px = p->diameter_px * w.scale;
  o.centre_sigma_px = 0.05;
  o.diameter_sigma_px = 0.06;
  return o;
}

// Random stops under the LEDs, single-LED fixes solved with the corrected
// mount as the localizer does, each fed back as evidence.
void drive(MountCalibration& cal, const World& w, int fixes, std::uint32_t seed, bool two_leds = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-0.8, 0.8), yaw(-std::numbers::pi, std::numbers::pi);
  const SingleLedOptions single{FlatFloor{0.0, 0.01}, true};
  MultiLedOptions multi;
  multi.floor = FlatFloor{0.0, 0.01};
  int done = 0;
  while (done < fixes) {
    const Led& a = leds()[0];
    const Pose2 pose{(two_leds ? 1.7 : a.position_m.x()) + xy(rng), a.position_m.y() + xy(rng), 0.0, yaw(rng)};
    const MountCorrection c = cal.correction();
    const Mount mount = corrected_mount(configured(), c);
    std::vector<LedObservation> seen;
    for (const Led& led : leds()) {
      if (auto o = observe(w, pose, led)) seen.push_back(*o);
      if (!two_leds) break;
    }
    if (seen.empty() || (two_leds && seen.size() < 2)) continue;
    std::vector<LedObservation> corrected = seen;
    for (LedObservation& o : corrected) o.diameter_px /= 1.0 + c.diameter_scale;
    FixEvidence e;
    e.observations = seen;
    e.floor = FlatFloor{0.0, 0.01};
    e.speed_mps = 0.0;  // at a stop
    e.yaw_rate_rad_per_s = 0.0;
    if (two_leds) {
      auto fix = solve_multi_led(corrected, std::nullopt, camera(), mount, multi);
      ASSERT_TRUE(fix.ok()) << fix.error().message;
      e.pose = fix->pose;
    } else {
      const YawMeasurement yaw_meas{pose.yaw_rad, 0.3 * kDeg};
      auto fix = solve_single_led(corrected.front(), yaw_meas, camera(), mount, single);
      ASSERT_TRUE(fix.ok()) << fix.error().message;
      e.pose = fix->pose;
      e.yaw = yaw_meas;
    }
    cal.add(e, camera(), configured());
    ++done;
  }
}

MountCalibration make(MountCalibrationConfig c = {}) {
  auto cal = MountCalibration::create(c);
  EXPECT_TRUE(cal.ok());
  return std::move(cal).value();
}

Mount tilted(double roll_rad, double pitch_rad) {
  MountCorrection c;
  c.roll_rad = roll_rad;
  c.pitch_rad = pitch_rad;
  return corrected_mount(configured(), c);
}

TEST(MountCalibrationTest, StartsAtZeroWithThePriorsSigma) {
  MountCalibration cal = make();
  EXPECT_EQ(cal.correction().roll_rad, 0.0);
  EXPECT_EQ(cal.correction().pitch_rad, 0.0);
  EXPECT_NEAR(cal.correction().roll_sigma_rad, 0.5 * kDeg, 1e-12);
  EXPECT_EQ(cal.correction().fixes_used, 0);
}

TEST(MountCalibrationTest, SingleLedFixesOnAFlatFloorRevealTheTilt) {
  const World w{tilted(-0.8 * kDeg, 0.3 * kDeg), 1.0};
  MountCalibration cal = make();
  drive(cal, w, 300, 7);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(cal.correction().roll_rad, -0.8 * kDeg, 0.03 * kDeg);
  EXPECT_NEAR(cal.correction().pitch_rad, 0.3 * kDeg, 0.03 * kDeg);
  EXPECT_NEAR(cal.correction().diameter_scale, 0.0, 1e-3);
  EXPECT_LT(cal.correction().roll_sigma_rad, 0.1 * kDeg);  // from 0.5 degrees a priori
}

TEST(MountCalibrationTest, ADiscScaleIsNotReadAsTilt) {
  const World w{configured(), 1.006};  // e.g. a focal length 0.6 % off
  MountCalibration cal = make();
  drive(cal, w, 300, 11);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(cal.correction().diameter_scale, 0.006, 5e-4);
  EXPECT_NEAR(cal.correction().roll_rad, 0.0, 0.03 * kDeg);
  EXPECT_NEAR(cal.correction().pitch_rad, 0.0, 0.03 * kDeg);
}

TEST(MountCalibrationTest, TwoLedFixesWithoutYawRevealTheTilt) {
  const World w{tilted(0.5 * kDeg, -0.6 * kDeg), 1.0};
  MountCalibration cal = make();
  drive(cal, w, 100, 3, /*two_leds=*/true);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(cal.correction().roll_rad, 0.5 * kDeg, 0.03 * kDeg);
  EXPECT_NEAR(cal.correction().pitch_rad, -0.6 * kDeg, 0.03 * kDeg);
}

TEST(MountCalibrationTest, TheEstimateIsBoundedAndForgetsAMountThatMoved) {
  MountCalibrationConfig config;
  config.forgetting = 0.98;  // a memory of ~50 fixes, so the test is short
  MountCalibration cal = make(config);
  drive(cal, World{tilted(0.6 * kDeg, 0.0), 1.0}, 200, 5);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(cal.correction().roll_rad, 0.6 * kDeg, 0.05 * kDeg);
  // The camera was knocked: the estimate follows.
  drive(cal, World{tilted(-0.4 * kDeg, 0.2 * kDeg), 1.0}, 300, 6);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(cal.correction().roll_rad, -0.4 * kDeg, 0.05 * kDeg);
  EXPECT_NEAR(cal.correction().pitch_rad, 0.2 * kDeg, 0.05 * kDeg);
  // Far beyond what a mount may be off: clamped, never beyond.
  drive(cal, World{tilted(8.0 * kDeg, 0.0), 1.0}, 300, 8);
  if (HasFatalFailure()) return;
  EXPECT_LE(std::abs(cal.correction().roll_rad), kMaxMountTiltRad + 1e-12);
}

// A robot's next session starts where its last one stopped: the state
// carried over gives the same estimate, and goes on learning from there.
TEST(MountCalibrationTest, AStateCarriedIntoTheNextSessionContinuesTheEstimate) {
  const World w{tilted(-0.8 * kDeg, 0.3 * kDeg), 1.0};
  MountCalibration first = make();
  drive(first, w, 60, 11);
  if (HasFatalFailure()) return;
  MountCalibration next = make();
  ASSERT_TRUE(next.restore(first.state()));
  EXPECT_EQ(next.correction().roll_rad, first.correction().roll_rad);
  EXPECT_EQ(next.correction().pitch_rad, first.correction().pitch_rad);
  EXPECT_EQ(next.correction().diameter_scale, first.correction().diameter_scale);
  EXPECT_EQ(next.correction().fixes_used, first.correction().fixes_used);
  drive(first, w, 20, 12);
  drive(next, w, 20, 12);
  if (HasFatalFailure()) return;
  EXPECT_NEAR(next.correction().roll_rad, first.correction().roll_rad, 1e-12);
  EXPECT_NEAR(next.correction().pitch_rad, first.correction().pitch_rad, 1e-12);
}

TEST(MountCalibrationTest, AStoredStateThatCannotBeTrueIsRefused) {
  MountCalibration cal = make();
  MountCalibrationState bad;
  bad.information(0, 1) = 1.0;  // not symmetric
  EXPECT_FALSE(cal.restore(bad));
  bad = MountCalibrationState{};
  bad.information(2, 2) = -1.0;  // not positive semi-definite
  EXPECT_FALSE(cal.restore(bad));
  bad = MountCalibrationState{};
  bad.information_vector(0) = std::nan("");
  EXPECT_FALSE(cal.restore(bad));
  bad = MountCalibrationState{};
  bad.fixes_used = -1;
  EXPECT_FALSE(cal.restore(bad));
  EXPECT_EQ(cal.correction().fixes_used, 0);  // nothing changed
  EXPECT_EQ(cal.correction().roll_rad, 0.0);
}

// A moving rolling-shutter camera distorts the disc: only fixes made at a
// stop teach the estimate, and a fix whose motion nothing tells is not used.
TEST(MountCalibrationTest, OnlyFixesAtAStopAreUsed) {
  const World w{tilted(0.5 * kDeg, 0.0), 1.0};
  const Pose2 pose{1.4, 1.5, 0.0, 0.3};
  auto o = observe(w, pose, leds()[0]);
  ASSERT_TRUE(o);
  FixEvidence e;
  e.observations = {*o};
  e.pose = pose;
  e.yaw = YawMeasurement{pose.yaw_rad, 0.3 * kDeg};
  e.floor = FlatFloor{0.0, 0.01};
  MountCalibration cal = make();
  EXPECT_FALSE(cal.add(e, camera(), configured()));  // motion unknown
  e.speed_mps = 0.3;
  e.yaw_rate_rad_per_s = 0.0;
  EXPECT_FALSE(cal.add(e, camera(), configured()));  // driving
  e.speed_mps = 0.0;
  e.yaw_rate_rad_per_s = -0.4;
  EXPECT_FALSE(cal.add(e, camera(), configured()));  // turning
  EXPECT_EQ(cal.correction().fixes_used, 0);
  e.yaw_rate_rad_per_s = 0.01;
  EXPECT_TRUE(cal.add(e, camera(), configured()));
  EXPECT_EQ(cal.correction().fixes_used, 1);
}

TEST(MountCalibrationTest, AFixThatDoesNotFitIsNotUsed) {
  MountCalibration cal = make();
  const World w{configured(), 1.0};
  const Pose2 pose{1.4, 1.5, 0.0, 0.3};
  auto o = observe(w, pose, leds()[0]);
  ASSERT_TRUE(o);
  FixEvidence e;
  e.observations = {*o};
  e.observations[0].diameter_px *= 1.2;  // a disc 20 % too large: no mount explains it
  e.pose = pose;
  e.yaw = YawMeasurement{pose.yaw_rad, 0.3 * kDeg};
  e.floor = FlatFloor{0.0, 0.01};
  e.speed_mps = 0.0;
  e.yaw_rate_rad_per_s = 0.0;
  EXPECT_FALSE(cal.add(e, camera(), configured()));
  EXPECT_EQ(cal.correction().fixes_used, 0);
  EXPECT_EQ(cal.correction().roll_rad, 0.0);
}

TEST(MountCalibrationTest, RejectsBadConfigNamingTheField) {
  MountCalibrationConfig c;
  c.forgetting = 1.5;
  auto cal = MountCalibration::create(c);
  ASSERT_FALSE(cal.ok());
  EXPECT_NE(cal.error().message.find("forgetting"), std::string::npos);
}

}  // namespace
}  // namespace vlp
