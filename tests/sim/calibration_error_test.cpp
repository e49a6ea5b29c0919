// The calibration errors the simulator renders with have the stated 1-sigma
// sizes per axis, zero mean, and leave the mount a proper rotation: the
// calibration-error target is only meaningful if the draws are what it says.

#include "sim/calibration_error.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace vlp::sim {
namespace {

struct Moments {
  double mean = 0.0;
  double sd = 0.0;
};

Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(m.sd / static_cast<double>(v.size() - 1));
  return m;
}

Calibration nominal() {
  Calibration c;
  c.camera.width_px = 2048;
  c.camera.height_px = 1536;
  c.camera.fx_px = c.camera.fy_px = 2196.0;
  c.camera.cx_px = 1023.5;
  c.camera.cy_px = 767.5;
  c.camera.line_time_s = 20e-6;
  c.camera.exposure_s = 50e-6;
  c.mount.translation_m = Eigen::Vector3d(0.05, 0.0, 0.20);
  // A mount that is not the identity: the error must be a small rotation on
  // top of it, whatever the nominal one.
  c.mount.rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Led led;
  led.id = 1;
  led.frequency_hz = 2000.0;
  led.position_m = Eigen::Vector3d(1.0, 2.0, 2.73);
  c.map.leds = {led};
  return c;
}

TEST(CalibrationError, DrawsHaveTheStatedSigmaPerAxis) {
  const Calibration n = nominal();
  const CalibrationErrorParams p;
  RandomStream rng(7, RandomStreamId::kCalibrationError);
  constexpr int kDraws = 4000;  // sd known to about 1.1 %
  std::vector<double> focal, cx, cy, rot[3], trans[3], led[3];
  for (int k = 0; k < kDraws; ++k) {
    const Calibration t = perturb_calibration(n, p, rng);
    ASSERT_TRUE(validate(t.mount).ok());
    EXPECT_DOUBLE_EQ(t.camera.fx_px / n.camera.fx_px, t.camera.fy_px / n.camera.fy_px);
    focal.push_back(t.camera.fx_px / n.camera.fx_px - 1.0);
    cx.push_back(t.camera.cx_px - n.camera.cx_px);
    cy.push_back(t.camera.cy_px - n.camera.cy_px);
    const Eigen::AngleAxisd e(t.mount.rotation * n.mount.rotation.transpose());
    const Eigen::Vector3d w = e.angle() * e.axis();
    for (int i = 0; i < 3; ++i) {
      rot[i].push_back(w[i]);
      trans[i].push_back(t.mount.translation_m[i] - n.mount.translation_m[i]);
      led[i].push_back(t.map.leds[0].position_m[i] - n.map.leds[0].position_m[i]);
    }
  }
  auto expect_sigma = [](const std::vector<double>& v, double sigma, const char* what) {
    const Moments m = moments(v);
    EXPECT_NEAR(m.sd, sigma, 0.05 * sigma) << what;
    EXPECT_NEAR(m.mean, 0.0, 0.1 * sigma) << what;
  };
  expect_sigma(focal, p.focal_length_rel_sigma, "focal length");
  expect_sigma(cx, p.principal_point_sigma_px, "cx");
  expect_sigma(cy, p.principal_point_sigma_px, "cy");
  for (int i = 0; i < 3; ++i) {
    expect_sigma(rot[i], p.mount_rotation_sigma_rad, "mount rotation axis");
    expect_sigma(trans[i], p.mount_translation_sigma_m, "mount translation axis");
    expect_sigma(led[i], p.led_position_sigma_m, "LED position axis");
  }
  // The values: 0.3 degree, 5 mm, 1 cm, 0.3 %, 2 px.
  EXPECT_NEAR(p.mount_rotation_sigma_rad, 0.3 * std::numbers::pi / 180.0, 1e-12);
}

TEST(CalibrationError, ZeroSigmasLeaveTheCalibrationAlone) {
  const Calibration n = nominal();
  CalibrationErrorParams none;
  none.led_position_sigma_m = none.focal_length_rel_sigma = none.principal_point_sigma_px = 0.0;
  none.mount_rotation_sigma_rad = none.mount_translation_sigma_m = 0.0;
  RandomStream rng(7, RandomStreamId::kCalibrationError);
  const Calibration t = perturb_calibration(n, none, rng);
  EXPECT_EQ(t.camera.fx_px, n.camera.fx_px);
  EXPECT_EQ(t.camera.cx_px, n.camera.cx_px);
  EXPECT_TRUE(t.mount.rotation.isApprox(n.mount.rotation, 1e-15));
  EXPECT_EQ(t.mount.translation_m, n.mount.translation_m);
  EXPECT_EQ(t.map.leds[0].position_m, n.map.leds[0].position_m);
}

}  // namespace
}  // namespace vlp::sim
