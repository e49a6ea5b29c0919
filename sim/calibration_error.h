#pragma once
// Calibration errors: the camera, mount and LED map a real installation
// believes in differ from the real ones by a few millimetres, pixels and
// tenths of a degree. The simulator renders with a perturbed ("true") set and
// writes the nominal one, so evaluation sees what real installations see.

#include <numbers>

#include "core/camera_model.h"
#include "core/led_map.h"
#include "sim/random.h"

namespace vlp::sim {

// 1-sigma errors, independent per axis (the "realistic" values).
struct CalibrationErrorParams {
  double led_position_sigma_m = 0.01;
  double focal_length_rel_sigma = 0.003;   // fx and fy scaled together
  double principal_point_sigma_px = 2.0;
  double mount_rotation_sigma_rad = 0.3 * std::numbers::pi / 180.0;  // about each axis
  double mount_translation_sigma_m = 0.005;
};

struct Calibration {
  CameraModel camera;
  Mount mount;
  LedMap map;
};

// The nominal calibration with errors drawn from `rng`; the mount stays a
// proper rotation (perturbed by a small rotation vector).
Calibration perturb_calibration(const Calibration& nominal, const CalibrationErrorParams& params, RandomStream& rng);

}  // namespace vlp::sim
