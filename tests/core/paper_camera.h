#pragma once
// The camera of the single-LED paper's experiment as the core tests use it:
// 2048x1536, 50 degrees of view, 20 us per row, no distortion, looking
// straight up from 20 cm above base_link and 5 cm forward.

#include <Eigen/Core>

#include "core/camera_model.h"

namespace vlp::test {

inline CameraModel paper_camera() {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = 2e-5;
  c.exposure_s = 5e-5;
  return c;
}

inline Mount paper_mount() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.20);
  return m;
}

}  // namespace vlp::test
