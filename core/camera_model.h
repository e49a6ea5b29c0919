#pragma once
// Camera and mount as the recording format defines them
// (../shared/recording-format.md): OpenCV pinhole with k1 k2 p1 p2 k3
// distortion, camera frame x right / y down / z along the optical axis, a
// rolling shutter whose row r starts exposing r * line_time_s after row 0, and
// the camera frame's pose in base_link (REP-103: x forward, y left, z up).

#include <array>
#include <optional>

#include <Eigen/Core>

#include "core/expected.h"

namespace vlp {

// Named limits for values that come from outside (recordings, handshakes).
inline constexpr int kMaxSensorWidthPx = 16384;
inline constexpr int kMaxSensorHeightPx = 16384;
inline constexpr double kMinLineTimeS = 1e-7;
inline constexpr double kMaxLineTimeS = 1e-3;
inline constexpr double kMaxExposureS = 1.0;
inline constexpr double kMaxMountOffsetM = 10.0;
// A mount rotation may deviate from orthonormal by this much (rounding in
// files that store it with a few decimals).
inline constexpr double kMountRotationTolerance = 1e-6;

struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  double line_time_s = 0.0;            // start-to-start delay between sensor rows
  double exposure_s = 0.0;             // each row's exposure time

  // Time from the frame's t_ns (row 0 starts exposing) to the middle of
  // row `row`'s exposure window: the instant a feature on that row was seen.
  double row_mid_exposure_s(double row) const { return row * line_time_s + 0.5 * exposure_s; }
  // ... and to the end of that row's exposure.
  double row_exposure_end_s(double row) const { return row * line_time_s + exposure_s; }
};

// Camera frame in base_link: p_base = rotation * p_cam + translation_m.
struct Mount {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
};

// Checks every field against its limit (finite, positive focal lengths,
// principal point inside the sensor, line and exposure times in range).
Status validate(const CameraModel& camera);
// Checks the rotation is orthonormal with determinant +1 and all is finite.
Status validate(const Mount& mount);

// Normalized image coordinates (x/z, y/z) -> distorted pixel coordinates.
Eigen::Vector2d distort_to_pixel(const CameraModel& camera, const Eigen::Vector2d& normalized);
// d(distorted normalized coordinates) / d(normalized coordinates): the local
// stretch of the lens, used to carry image areas through the distortion.
Eigen::Matrix2d distortion_jacobian(const CameraModel& camera, const Eigen::Vector2d& normalized);
// Distorted pixel -> undistorted normalized coordinates (iterative inverse of
// distort_to_pixel; accurate to well under 1e-3 px inside the sensor).
Eigen::Vector2d undistort_pixel(const CameraModel& camera, const Eigen::Vector2d& pixel);
// A point in the camera frame -> its distorted pixel; nullopt behind the
// camera, or so far off-axis that the distortion polynomial folds back
// (its Jacobian is no longer a positive stretch in both directions) and the
// pixel would lie.
std::optional<Eigen::Vector2d> project(const CameraModel& camera, const Eigen::Vector3d& p_cam);

}  // namespace vlp
