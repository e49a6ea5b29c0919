#include "sim/calibration_error.h"

#include <Eigen/Geometry>

namespace vlp::sim {

Calibration perturb_calibration(const Calibration& nominal, const CalibrationErrorParams& params, RandomStream& rng) {
  Calibration truth = nominal;
  const double focal_scale = 1.0 + rng.normal(0.0, params.focal_length_rel_sigma);
  truth.camera.fx_px *= focal_scale;
  truth.camera.fy_px *= focal_scale;
  truth.camera.cx_px += rng.normal(0.0, params.principal_point_sigma_px);
  truth.camera.cy_px += rng.normal(0.0, params.principal_point_sigma_px);

  Eigen::Vector3d rotation_vector;
  for (int i = 0; i < 3; ++i) rotation_vector[i] = rng.normal(0.0, params.mount_rotation_sigma_rad);
  const double angle = rotation_vector.norm();
  if (angle > 0.0) {
    truth.mount.rotation = Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix() * nominal.mount.rotation;
  }
  for (int i = 0; i < 3; ++i) truth.mount.translation_m[i] += rng.normal(0.0, params.mount_translation_sigma_m);

  for (auto& led : truth.map.leds)
    for (int i = 0; i < 3; ++i) led.position_m[i] += rng.normal(0.0, params.led_position_sigma_m);
  return truth;
}

}  // namespace vlp::sim
