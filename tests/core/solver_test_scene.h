#pragma once
// A camera, a tilted mount and ceiling LEDs like the single-LED paper's
// (about 50 degrees of view, LEDs at 2.73 m), and exact observations of them
// from a known pose: the analytic truth the solver tests compare against.

#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include "core/camera_model.h"
#include "core/led_map.h"
#include "core/solver_common.h"

namespace vlp::test {

inline CameraModel scene_camera() {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = 2196.0;
  c.fy_px = 2190.0;
  c.cx_px = 1030.2;
  c.cy_px = 760.8;
  c.distortion = {-0.08, 0.02, 0.0007, -0.0004, -0.003};
  c.line_time_s = 2e-5;
  c.exposure_s = 5e-5;
  return c;
}

// Camera 20 cm up, 5 cm forward, tilted 3 degrees about an axis between x
// and y (a realistic mounting error), image x along base_link x.
inline Mount scene_mount() {
  Mount m;
  m.rotation = Eigen::AngleAxisd(3.0 * std::numbers::pi / 180.0, Eigen::Vector3d(1.0, 0.6, 0.0).normalized()).toRotationMatrix();
  m.translation_m = Eigen::Vector3d(0.05, 0.01, 0.20);
  return m;
}

inline Led scene_led(std::uint32_t id, double x, double y, double z = 2.73) {
  return Led{id, 1000.0 + 500.0 * id, Eigen::Vector3d(x, y, z), 0.15};
}

// The observation a perfect decoder would report for `led` seen from
// base_link at `frame_pose` moved by `frame_to_observation`.
inline std::optional<LedObservation> observe(const CameraModel& camera, const Mount& mount, const Pose2& frame_pose,
                                             const Led& led, const Pose2& frame_to_observation = {}) {
  const auto predicted = predict_observation(camera, mount, compose(frame_pose, frame_to_observation), led);
  if (!predicted) return std::nullopt;
  LedObservation o;
  o.led = led;
  o.u_px = predicted->centre_px.x();
  o.v_px = predicted->centre_px.y();
  o.diameter_px = predicted->diameter_px;
  o.centre_sigma_px = 0.3;
  o.diameter_sigma_px = 0.4;
  o.t_offset_ns = s_to_ns(camera.row_mid_exposure_s(o.v_px));
  o.frame_to_observation = frame_to_observation;
  return o;
}

}  // namespace vlp::test
