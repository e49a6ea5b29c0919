// The yardstick vlp-eval holds the pipeline against under calibration
// errors (tools/eval/calibration_draw.h), checked against geometry worked out
// by hand: a robot standing with its camera right under an LED 2.53 m above
// it, one calibration error at a time.

#include "tools/eval/calibration_draw.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/scenario_common.h"

namespace vlp {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kCameraToLedM = 2.73 - 0.20;  // LED height minus the mount's

struct Scene {
  sim::ScenarioSpec spec;
  sim::Calibration written;
};

Scene under_the_led(double yaw_rad) {
  Scene s;
  auto camera = sim::scenario_camera(sim::ScenarioOptions{}, 20e-6);
  EXPECT_TRUE(camera.ok());
  s.spec.camera = *camera;
  s.spec.mount = sim::scenario_mount();
  s.spec.map.leds = {sim::make_led(1, 2000.0, 2.0, 1.0)};
  // The camera sits 5 cm ahead of base_link: base_link 5 cm behind the LED.
  const Pose2 stop{2.0 - 0.05 * std::cos(yaw_rad), 1.0 - 0.05 * std::sin(yaw_rad), 0.0, yaw_rad};
  sim::TrajectoryBuilder builder(stop);
  builder.hold(1.0);
  auto trajectory = builder.build();
  EXPECT_TRUE(trajectory.ok());
  s.spec.trajectory = *trajectory;
  s.spec.frame_times_s = {0.1, 0.5};
  s.written = sim::Calibration{s.spec.camera, s.spec.mount, s.spec.map};
  return s;
}

TEST(CalibrationDraw, ExactCalibrationExplainsNoError) {
  const Scene s = under_the_led(0.3);
  const auto e = eval::explained_error_cm(s.spec, s.written, s.written);
  ASSERT_EQ(e.count, 2u);
  EXPECT_LT(e.max, 1e-4);
}

TEST(CalibrationDraw, MountTiltMovesTheFixByHeightTimesTangent) {
  for (double yaw : {0.0, 1.0, -2.5}) {
    const Scene s = under_the_led(yaw);
    sim::Calibration rendered = s.written;
    const double tilt_rad = 0.3 * kDegToRad;
    rendered.mount.rotation = Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const auto e = eval::explained_error_cm(s.spec, s.written, rendered);
    ASSERT_EQ(e.count, 2u);
    // 0.3 degree at 2.53 m: 1.32 cm, whatever the heading.
    EXPECT_NEAR(e.mean, 100.0 * kCameraToLedM * std::tan(tilt_rad), 0.01) << "yaw " << yaw;
    const auto size = eval::describe_draw(s.written, rendered);
    EXPECT_NEAR(size.mount_tilt_deg, 0.3, 1e-9);
    EXPECT_NEAR(size.mount_tilt_x_deg, 0.3, 1e-9);
    EXPECT_NEAR(size.mount_yaw_deg, 0.0, 1e-9);
  }
}

TEST(CalibrationDraw, LedAndMountShiftsMoveTheFixByTheirLength) {
  const Scene s = under_the_led(0.7);
  sim::Calibration rendered = s.written;
  rendered.map.leds[0].position_m += Eigen::Vector3d(0.006, -0.008, 0.0);  // 1 cm
  auto e = eval::explained_error_cm(s.spec, s.written, rendered);
  EXPECT_NEAR(e.mean, 1.0, 1e-3);
  EXPECT_NEAR(eval::describe_draw(s.written, rendered).led_shift_mm, 10.0, 1e-9);

  rendered = s.written;
  rendered.mount.translation_m += Eigen::Vector3d(0.003, 0.004, 0.0);  // 5 mm
  e = eval::explained_error_cm(s.spec, s.written, rendered);
  EXPECT_NEAR(e.mean, 0.5, 1e-3);
  EXPECT_NEAR(eval::describe_draw(s.written, rendered).mount_shift_mm, 5.0, 1e-9);
}

TEST(CalibrationDraw, PrincipalPointShiftMovesTheFixByItsAngle) {
  const Scene s = under_the_led(0.0);
  sim::Calibration rendered = s.written;
  rendered.camera.cx_px += 2.0;
  const auto e = eval::explained_error_cm(s.spec, s.written, rendered);
  // 2 px at fx 2196 px seen 2.53 m away.
  EXPECT_NEAR(e.mean, 100.0 * kCameraToLedM * 2.0 / s.written.camera.fx_px, 1e-3);
  EXPECT_NEAR(eval::describe_draw(s.written, rendered).principal_point_px, 2.0, 1e-12);
}

}  // namespace
}  // namespace vlp
