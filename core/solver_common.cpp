#include "core/solver_common.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

namespace vlp {
namespace {

std::string str(double v) { return std::to_string(v); }

std::string led_name(const LedObservation& o) { return "LED " + std::to_string(o.led.id); }

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

double PoseFix::yaw_sigma_rad() const { return std::sqrt(std::max(0.0, covariance(5, 5))); }

double PoseFix::horizontal_sigma_m() const {
  // Largest eigenvalue of the symmetric 2x2 xy block, in closed form.
  const double a = covariance(0, 0), b = covariance(0, 1), c = covariance(1, 1);
  const double mean = 0.5 * (a + c);
  const double half_diff = 0.5 * (a - c);
  return std::sqrt(std::max(0.0, mean + std::sqrt(half_diff * half_diff + b * b)));
}

Status validate(const LedObservation& o, const CameraModel& camera) {
  if (!o.led.position_m.allFinite()) {
    return make_error(ErrorCode::kInvalidArgument, led_name(o) + " has a non-finite map position");
  }
  if (!in_range(o.led.diameter_m, kMinLedDiameterM, kMaxLedDiameterM)) {
    return make_error(ErrorCode::kInvalidArgument, led_name(o) + " map diameter_m " + str(o.led.diameter_m) +
                                                       " outside " + str(kMinLedDiameterM) + ".." +
                                                       str(kMaxLedDiameterM));
  }
  if (!std::isfinite(o.diameter_px) || o.diameter_px <= 0.0) {
    return make_error(ErrorCode::kInvalidArgument, led_name(o) + " diameter_px " + str(o.diameter_px) +
                                                       " is not positive");
  }
  if (!std::isfinite(o.u_px) || !std::isfinite(o.v_px)) {
    return make_error(ErrorCode::kInvalidArgument,
                      led_name(o) + " centre (" + str(o.u_px) + ", " + str(o.v_px) + ") px is not finite");
  }
  const double margin_px = kMaxCentreOutsideSensorDiameters * o.diameter_px;
  if (o.u_px < -margin_px || o.u_px > camera.width_px + margin_px || o.v_px < -margin_px ||
      o.v_px > camera.height_px + margin_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      led_name(o) + " centre (" + str(o.u_px) + ", " + str(o.v_px) + ") px lies outside the " +
                          std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) + " sensor");
  }
  if (!in_range(o.centre_sigma_px, kMinSigmaPx, kMaxSigmaPx)) {
    return make_error(ErrorCode::kInvalidArgument, led_name(o) + " centre_sigma_px " + str(o.centre_sigma_px) +
                                                       " outside " + str(kMinSigmaPx) + ".." + str(kMaxSigmaPx));
  }
  if (!in_range(o.diameter_sigma_px, kMinSigmaPx, kMaxSigmaPx)) {
    return make_error(ErrorCode::kInvalidArgument, led_name(o) + " diameter_sigma_px " +
                                                       str(o.diameter_sigma_px) + " outside " + str(kMinSigmaPx) +
                                                       ".." + str(kMaxSigmaPx));
  }
  const Pose2& m = o.frame_to_observation;
  if (!std::isfinite(m.x_m) || !std::isfinite(m.y_m) || !std::isfinite(m.z_m) || !std::isfinite(m.yaw_rad)) {
    return make_error(ErrorCode::kInvalidArgument, led_name(o) + " frame_to_observation is not finite");
  }
  return Status::Ok();
}

Status validate(const YawMeasurement& yaw) {
  if (!std::isfinite(yaw.yaw_rad)) {
    return make_error(ErrorCode::kInvalidArgument, "yaw " + str(yaw.yaw_rad) + " rad is not finite");
  }
  if (!in_range(yaw.sigma_rad, kMinYawSigmaRad, kMaxYawSigmaRad)) {
    return make_error(ErrorCode::kInvalidArgument, "yaw sigma " + str(yaw.sigma_rad) + " rad outside " +
                                                       str(kMinYawSigmaRad) + ".." + str(kMaxYawSigmaRad));
  }
  return Status::Ok();
}

Status validate(const FlatFloor& floor) {
  if (!std::isfinite(floor.z_m) || std::abs(floor.z_m) > kMaxMapCoordinateM) {
    return make_error(ErrorCode::kInvalidArgument, "floor z " + str(floor.z_m) + " m is not a map height");
  }
  if (!in_range(floor.sigma_m, kMinFloorSigmaM, kMaxFloorSigmaM)) {
    return make_error(ErrorCode::kInvalidArgument, "floor sigma " + str(floor.sigma_m) + " m outside " +
                                                       str(kMinFloorSigmaM) + ".." + str(kMaxFloorSigmaM));
  }
  return Status::Ok();
}

Eigen::Vector3d disc_normal_in_camera(const Mount& mount) {
  return mount.rotation.transpose() * Eigen::Vector3d::UnitZ();
}

std::optional<double> predicted_diameter_px(const CameraModel& camera, const Eigen::Vector3d& p_cam,
                                            const Eigen::Vector3d& normal_cam, double diameter_m) {
  if (!p_cam.allFinite() || p_cam.z() <= 0.0) return std::nullopt;
  const Eigen::Vector3d r = p_cam / p_cam.z();
  const double det = distortion_jacobian(camera, r.head<2>()).determinant();
  if (det <= 0.0) return std::nullopt;
  return diameter_m * std::sqrt(camera.fx_px * camera.fy_px * det * std::abs(normal_cam.dot(r))) / p_cam.z();
}

std::optional<PredictedObservation> predict_observation(const CameraModel& camera, const Mount& mount,
                                                        const Pose2& base_link_in_map, const Led& led) {
  const double c = std::cos(base_link_in_map.yaw_rad), s = std::sin(base_link_in_map.yaw_rad);
  const Eigen::Vector3d d = led.position_m - Eigen::Vector3d(base_link_in_map.x_m, base_link_in_map.y_m,
                                                             base_link_in_map.z_m);
  const Eigen::Vector3d p_base(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  PredictedObservation out;
  out.p_cam = mount.rotation.transpose() * (p_base - mount.translation_m);
  const auto centre = project(camera, out.p_cam);
  if (!centre) return std::nullopt;
  const auto diameter = predicted_diameter_px(camera, out.p_cam, disc_normal_in_camera(mount), led.diameter_m);
  if (!diameter) return std::nullopt;
  out.centre_px = *centre;
  out.diameter_px = *diameter;
  return out;
}

double chi_square_tail_probability(double chi_square, int dof) {
  if (dof <= 0 || !(chi_square > 0.0)) return 1.0;
  // Wilson-Hilferty: (chi2 / k)^(1/3) is close to normal with mean
  // 1 - 2/(9k) and variance 2/(9k).
  const double k = static_cast<double>(dof);
  const double var = 2.0 / (9.0 * k);
  const double z = (std::cbrt(chi_square / k) - (1.0 - var)) / std::sqrt(var);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

Covariance6 covariance_from_xyz_yaw(const Eigen::Matrix4d& covariance_xyz_yaw) {
  static constexpr int kIndex[4] = {0, 1, 2, 5};  // x y z yaw in REP-103 order
  Covariance6 out = Covariance6::Zero();
  out(3, 3) = kUnobservedVariance;
  out(4, 4) = kUnobservedVariance;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) out(kIndex[i], kIndex[j]) = covariance_xyz_yaw(i, j);
  }
  return out;
}

}  // namespace vlp
