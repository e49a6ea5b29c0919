#include "core/camera_model.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>

namespace vlp {
namespace {

// Newton's method on the distortion converges quadratically from the
// distorted point itself; a handful of steps reach machine precision for any
// lens the model describes well. The bound keeps a pathological lens (or a
// pixel far outside the sensor) from looping.
constexpr int kMaxUndistortIterations = 20;
// Stop once the re-distorted point is this close to the pixel, in pixels.
constexpr double kUndistortTolerancePx = 1e-9;
// Step halvings per iteration when a Newton step overshoots.
constexpr int kMaxStepHalvings = 8;

bool finite(double v) { return std::isfinite(v); }

std::string str(double v) { return std::to_string(v); }

Eigen::Vector2d distort_normalized(const std::array<double, 5>& d, const Eigen::Vector2d& p) {
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

}  // namespace

Status validate(const CameraModel& camera) {
  if (camera.width_px <= 0 || camera.width_px > kMaxSensorWidthPx) {
    return make_error(ErrorCode::kInvalidArgument, "camera width " + std::to_string(camera.width_px) +
                                                       " px outside 1.." + std::to_string(kMaxSensorWidthPx));
  }
  if (camera.height_px <= 0 || camera.height_px > kMaxSensorHeightPx) {
    return make_error(ErrorCode::kInvalidArgument, "camera height " + std::to_string(camera.height_px) +
                                                       " px outside 1.." + std::to_string(kMaxSensorHeightPx));
  }
  if (!finite(camera.fx_px) || camera.fx_px <= 0.0) {
    return make_error(ErrorCode::kInvalidArgument, "camera fx " + str(camera.fx_px) + " px is not positive");
  }
  if (!finite(camera.fy_px) || camera.fy_px <= 0.0) {
    return make_error(ErrorCode::kInvalidArgument, "camera fy " + str(camera.fy_px) + " px is not positive");
  }
  if (!finite(camera.cx_px) || camera.cx_px < 0.0 || camera.cx_px > camera.width_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      "camera cx " + str(camera.cx_px) + " px outside the sensor width " +
                          std::to_string(camera.width_px));
  }
  if (!finite(camera.cy_px) || camera.cy_px < 0.0 || camera.cy_px > camera.height_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      "camera cy " + str(camera.cy_px) + " px outside the sensor height " +
                          std::to_string(camera.height_px));
  }
  static constexpr const char* kNames[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) {
    if (!finite(camera.distortion[i])) {
      return make_error(ErrorCode::kInvalidArgument, std::string("camera distortion ") + kNames[i] + " " +
                                                         str(camera.distortion[i]) + " is not finite");
    }
  }
  if (!finite(camera.line_time_s) || camera.line_time_s < kMinLineTimeS || camera.line_time_s > kMaxLineTimeS) {
    return make_error(ErrorCode::kInvalidArgument, "camera line_time_s " + str(camera.line_time_s) +
                                                       " outside " + str(kMinLineTimeS) + ".." + str(kMaxLineTimeS));
  }
  if (!finite(camera.exposure_s) || camera.exposure_s <= 0.0 || camera.exposure_s > kMaxExposureS) {
    return make_error(ErrorCode::kInvalidArgument,
                      "camera exposure_s " + str(camera.exposure_s) + " outside (0, " + str(kMaxExposureS) + "]");
  }
  return Status::Ok();
}

Status validate(const Mount& mount) {
  if (!mount.rotation.allFinite()) {
    return make_error(ErrorCode::kInvalidArgument, "mount rotation has a non-finite element");
  }
  if (!mount.translation_m.allFinite()) {
    return make_error(ErrorCode::kInvalidArgument, "mount translation has a non-finite element");
  }
  const double orthonormality_error =
      (mount.rotation.transpose() * mount.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality_error > kMountRotationTolerance) {
    return make_error(ErrorCode::kInvalidArgument,
                      "mount rotation is not orthonormal (R^T R deviates from I by " + str(orthonormality_error) + ")");
  }
  const double det = mount.rotation.determinant();
  if (std::abs(det - 1.0) > kMountRotationTolerance) {
    return make_error(ErrorCode::kInvalidArgument,
                      "mount rotation determinant " + str(det) + " is not +1 (a reflection)");
  }
  const double offset_m = mount.translation_m.norm();
  if (offset_m > kMaxMountOffsetM) {
    return make_error(ErrorCode::kInvalidArgument, "mount translation " + str(offset_m) + " m exceeds " +
                                                       str(kMaxMountOffsetM) + " m");
  }
  return Status::Ok();
}

Eigen::Vector2d distort_to_pixel(const CameraModel& camera, const Eigen::Vector2d& normalized) {
  const Eigen::Vector2d d = distort_normalized(camera.distortion, normalized);
  return {camera.fx_px * d.x() + camera.cx_px, camera.fy_px * d.y() + camera.cy_px};
}

Eigen::Matrix2d distortion_jacobian(const CameraModel& camera, const Eigen::Vector2d& normalized) {
  const auto& d = camera.distortion;
  const double k1 = d[0], k2 = d[1], p1 = d[2], p2 = d[3], k3 = d[4];
  const double x = normalized.x(), y = normalized.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  // d(radial)/d(r2); d(r2)/dx = 2x.
  const double radial_slope = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  Eigen::Matrix2d j;
  j(0, 0) = radial + 2.0 * x * x * radial_slope + 2.0 * p1 * y + 6.0 * p2 * x;
  j(0, 1) = 2.0 * x * y * radial_slope + 2.0 * p1 * x + 2.0 * p2 * y;
  j(1, 0) = 2.0 * x * y * radial_slope + 2.0 * p1 * x + 2.0 * p2 * y;
  j(1, 1) = radial + 2.0 * y * y * radial_slope + 6.0 * p1 * y + 2.0 * p2 * x;
  return j;
}

Eigen::Vector2d undistort_pixel(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d target((pixel.x() - camera.cx_px) / camera.fx_px,
                               (pixel.y() - camera.cy_px) / camera.fy_px);
  // Errors are weighed in pixels so the tolerance means the same on both axes.
  const Eigen::Vector2d to_px(camera.fx_px, camera.fy_px);
  auto error_px = [&](const Eigen::Vector2d& p) {
    return (distort_normalized(camera.distortion, p) - target).cwiseProduct(to_px).norm();
  };
  Eigen::Vector2d p = target;
  double err = error_px(p);
  for (int i = 0; i < kMaxUndistortIterations && err > kUndistortTolerancePx; ++i) {
    const Eigen::Vector2d residual = distort_normalized(camera.distortion, p) - target;
    const Eigen::Matrix2d j = distortion_jacobian(camera, p);
    const double det = j.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12) break;
    Eigen::Vector2d step = j.inverse() * residual;
    // Halve an overshooting step: near the edge of a strongly distorted lens
    // a full Newton step can jump past the fold of the polynomial.
    bool improved = false;
    for (int h = 0; h <= kMaxStepHalvings; ++h) {
      const Eigen::Vector2d candidate = p - step;
      const double candidate_err = error_px(candidate);
      if (candidate_err < err) {
        p = candidate;
        err = candidate_err;
        improved = true;
        break;
      }
      step *= 0.5;
    }
    if (!improved) break;
  }
  return p;
}

std::optional<Eigen::Vector2d> project(const CameraModel& camera, const Eigen::Vector3d& p_cam) {
  if (!p_cam.allFinite() || p_cam.z() <= 0.0) return std::nullopt;
  const Eigen::Vector2d normalized(p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z());
  // Both stretches of the lens must be positive: one negative (det < 0) is
  // past the first fold; both negative (det > 0 again, but trace < 0) is
  // past the second, where the polynomial has turned the point through the
  // centre and would image a light far outside the view inside it.
  const Eigen::Matrix2d j = distortion_jacobian(camera, normalized);
  if (j.determinant() <= 0.0 || j.trace() <= 0.0) return std::nullopt;
  return distort_to_pixel(camera, normalized);
}

}  // namespace vlp
