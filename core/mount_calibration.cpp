#include "core/mount_calibration.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace vlp {
namespace {

// Unknowns of one fix: base_link x, y, z, yaw at the frame's t_ns; then the
// calibration: roll, pitch, diameter scale.
constexpr int kPose = 4;
constexpr int kTheta = 3;
constexpr int kUnknowns = kPose + kTheta;
// Central-difference steps: small against the quantities' own scales, large
// against double rounding of the pixel predictions.
constexpr double kStep[kUnknowns] = {1e-4, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5, 1e-5};

using Vector7 = Eigen::Matrix<double, kUnknowns, 1>;

// Whitened residuals (measurement - prediction) / sigma of one fix at the
// unknowns `x`; empty when a prediction fails (an LED behind the camera).
std::vector<double> residuals(const FixEvidence& fix, const CameraModel& camera, const Mount& mount,
                              const Vector7& x) {
  std::vector<double> r;
  const Pose2 pose{x[0], x[1], x[2], x[3]};
  MountCorrection c;
  c.roll_rad = x[4];
  c.pitch_rad = x[5];
  const Mount tilted = corrected_mount(mount, c);
  const double scale = 1.0 + x[6];
  for (const LedObservation& o : fix.observations) {
    const auto p = predict_observation(camera, tilted, compose(pose, o.frame_to_observation), o.led);
    if (!p) return {};
    r.push_back((o.u_px - p->centre_px.x()) / o.centre_sigma_px);
    r.push_back((o.v_px - p->centre_px.y()) / o.centre_sigma_px);
    if (fix.use_diameter) r.push_back((o.diameter_px - scale * p->diameter_px) / o.diameter_sigma_px);
  }
  if (fix.floor) r.push_back((fix.floor->z_m - x[2]) / fix.floor->sigma_m);
  if (fix.yaw) r.push_back(wrap_angle_rad(fix.yaw->yaw_rad - x[3]) / fix.yaw->sigma_rad);
  return r;
}

}  // namespace

Status validate(const MountCalibrationConfig& c) {
  auto bad = [](const std::string& what) { return make_error(ErrorCode::kInvalidArgument, what); };
  if (!(c.prior_tilt_sigma_rad > 0.0 && c.prior_tilt_sigma_rad <= kMaxMountTiltRad))
    return bad("mount calibration prior_tilt_sigma_rad " + std::to_string(c.prior_tilt_sigma_rad) +
               " is outside (0, " + std::to_string(kMaxMountTiltRad) + "]");
  if (!(c.prior_scale_sigma > 0.0 && c.prior_scale_sigma <= kMaxDiameterScale))
    return bad("mount calibration prior_scale_sigma " + std::to_string(c.prior_scale_sigma) + " is outside (0, " +
               std::to_string(kMaxDiameterScale) + "]");
  if (!(c.forgetting > 0.0 && c.forgetting <= 1.0))
    return bad("mount calibration forgetting " + std::to_string(c.forgetting) + " is outside (0, 1]");
  if (!(c.max_fix_chi_square > 0.0) || !std::isfinite(c.max_fix_chi_square))
    return bad("mount calibration max_fix_chi_square must be finite and > 0");
  if (!(c.max_speed_mps >= 0.0) || !std::isfinite(c.max_speed_mps))
    return bad("mount calibration max_speed_mps must be finite and >= 0");
  if (!(c.max_yaw_rate_rad_per_s >= 0.0) || !std::isfinite(c.max_yaw_rate_rad_per_s))
    return bad("mount calibration max_yaw_rate_rad_per_s must be finite and >= 0");
  return Status::Ok();
}

Status validate(const MountCalibrationState& state) {
  if (!state.information.allFinite() || !state.information_vector.allFinite())
    return make_error(ErrorCode::kInvalidArgument, "mount calibration state has non-finite values");
  if (state.fixes_used < 0)
    return make_error(ErrorCode::kInvalidArgument,
                      "mount calibration state fixes_used " + std::to_string(state.fixes_used) + " is negative");
  const double scale = std::max(1.0, state.information.cwiseAbs().maxCoeff());
  if ((state.information - state.information.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    return make_error(ErrorCode::kInvalidArgument, "mount calibration state information is not symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(state.information);
  if (eigen.eigenvalues().minCoeff() < -1e-9 * scale)
    return make_error(ErrorCode::kInvalidArgument,
                      "mount calibration state information is not positive semi-definite");
  return Status::Ok();
}

Mount corrected_mount(const Mount& mount, const MountCorrection& correction) {
  if (correction.roll_rad == 0.0 && correction.pitch_rad == 0.0) return mount;
  Mount out = mount;
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(correction.pitch_rad, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(correction.roll_rad, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  out.rotation = tilt * mount.rotation;
  return out;
}

Expected<MountCalibration> MountCalibration::create(const MountCalibrationConfig& config) {
  if (Status s = validate(config); !s) return s.error();
  return MountCalibration(config);
}

MountCalibration::MountCalibration(const MountCalibrationConfig& config) : config_(config) {
  const double t = 1.0 / (config.prior_tilt_sigma_rad * config.prior_tilt_sigma_rad);
  prior_information_ = Eigen::Vector3d(t, t, 1.0 / (config.prior_scale_sigma * config.prior_scale_sigma)).asDiagonal();
  update_estimate();
}

bool MountCalibration::add(const FixEvidence& fix, const CameraModel& camera, const Mount& mount) {
  if (!config_.enabled || fix.observations.empty()) return false;
  if (!fix.speed_mps || !(std::abs(*fix.speed_mps) <= config_.max_speed_mps)) return false;
  if (!fix.yaw_rate_rad_per_s || !(std::abs(*fix.yaw_rate_rad_per_s) <= config_.max_yaw_rate_rad_per_s)) return false;
  Vector7 x;
  x << fix.pose.x_m, fix.pose.y_m, fix.pose.z_m, fix.pose.yaw_rad, correction_.roll_rad, correction_.pitch_rad,
      correction_.diameter_scale;
  const std::vector<double> r0 = residuals(fix, camera, mount, x);
  if (r0.empty()) return false;
  const Eigen::Index m = static_cast<Eigen::Index>(r0.size());
  if (m <= kPose) return false;  // nothing left over once the pose is fitted
  // d(residual)/d(unknown) by central differences.
  Eigen::MatrixXd jacobian(m, kUnknowns);
  for (int k = 0; k < kUnknowns; ++k) {
    Vector7 plus = x, minus = x;
    plus[k] += kStep[k];
    minus[k] -= kStep[k];
    const std::vector<double> rp = residuals(fix, camera, mount, plus);
    const std::vector<double> rm = residuals(fix, camera, mount, minus);
    if (rp.size() != r0.size() || rm.size() != r0.size()) return false;
    for (Eigen::Index i = 0; i < m; ++i) {
      const double d = rp[static_cast<std::size_t>(i)] - rm[static_cast<std::size_t>(i)];
      jacobian(i, k) = -d / (2.0 * kStep[k]);  // of the prediction: r = z - h
    }
  }
  if (fix.yaw) {
    // The yaw residual is last and wraps at +-pi, where a difference would
    // jump by 2 pi: its derivative is exact instead.
    jacobian.row(m - 1).setZero();
    jacobian(m - 1, 3) = 1.0 / fix.yaw->sigma_rad;
  }
  const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(r0.data(), m);
  const Eigen::MatrixXd jp = jacobian.leftCols(kPose);
  const Eigen::MatrixXd jt = jacobian.rightCols(kTheta);
  const Eigen::Matrix4d app = jp.transpose() * jp;
  const Eigen::LDLT<Eigen::Matrix4d> app_solver(app);
  if (app_solver.info() != Eigen::Success || !(app_solver.rcond() > 1e-12)) return false;
  // What the pose cannot explain: the fix's chi-square at its best pose.
  const Eigen::Vector4d dp = app_solver.solve(jp.transpose() * r);
  const double chi_square = (r - jp * dp).squaredNorm();
  if (!(chi_square <= config_.max_fix_chi_square)) return false;

  // Marginalise the pose: theta's information from this fix, and the
  // information vector of the correction it asks for.
  const Eigen::Matrix<double, kPose, kTheta> apt = jp.transpose() * jt;
  const Eigen::Matrix3d info = jt.transpose() * jt - apt.transpose() * app_solver.solve(apt);
  const Eigen::Vector3d eta = jt.transpose() * r - apt.transpose() * dp;
  if (!info.allFinite() || !eta.allFinite()) return false;
  const Eigen::Vector3d theta(correction_.roll_rad, correction_.pitch_rad, correction_.diameter_scale);
  information_ = config_.forgetting * information_ + info;
  information_vector_ = config_.forgetting * information_vector_ + info * theta + eta;
  ++correction_.fixes_used;
  update_estimate();
  return true;
}

MountCalibrationState MountCalibration::state() const {
  return MountCalibrationState{information_, information_vector_, correction_.fixes_used};
}

Status MountCalibration::restore(const MountCalibrationState& state) {
  if (Status s = validate(state); !s) return s;
  information_ = state.information;
  information_vector_ = state.information_vector;
  correction_.fixes_used = state.fixes_used;
  update_estimate();
  return Status::Ok();
}

void MountCalibration::update_estimate() {
  const Eigen::Matrix3d total = prior_information_ + information_;
  const Eigen::LDLT<Eigen::Matrix3d> solver(total);
  const Eigen::Vector3d theta = solver.solve(information_vector_);
  const Eigen::Matrix3d covariance = solver.solve(Eigen::Matrix3d::Identity());
  if (!theta.allFinite() || !covariance.allFinite()) return;
  correction_.roll_rad = std::clamp(theta[0], -kMaxMountTiltRad, kMaxMountTiltRad);
  correction_.pitch_rad = std::clamp(theta[1], -kMaxMountTiltRad, kMaxMountTiltRad);
  correction_.diameter_scale = std::clamp(theta[2], -kMaxDiameterScale, kMaxDiameterScale);
  correction_.roll_sigma_rad = std::sqrt(std::max(covariance(0, 0), 0.0));
  correction_.pitch_sigma_rad = std::sqrt(std::max(covariance(1, 1), 0.0));
  correction_.diameter_scale_sigma = std::sqrt(std::max(covariance(2, 2), 0.0));
}

}  // namespace vlp
