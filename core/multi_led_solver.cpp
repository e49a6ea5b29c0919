#include "core/multi_led_solver.h"

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Dense>

namespace vlp {
namespace {

// x, y, z, yaw of base_link in the map at the frame's t_ns.
using State = Eigen::Vector4d;

// Step in normalized image coordinates for the slope of the lens's
// area scale (a polynomial: smooth far beyond this step).
constexpr double kLensStep = 1e-6;
// Levenberg-Marquardt damping: start almost Gauss-Newton, give up when the
// damping has grown so large that steps no longer move the state.
constexpr double kInitialDamping = 1e-6;
constexpr double kMinDamping = 1e-12;
constexpr double kMaxDamping = 1e12;
// Converged when a step changes the cost by less than this fraction: with
// noisy measurements the minimum's cost is far from zero, and steps below
// this only chase rounding.
constexpr double kConvergedCostFraction = 1e-10;
// LEDs closer together than this horizontally cannot fix the yaw.
constexpr double kMinHorizontalSpreadM = 1e-3;
// The information matrix's reciprocal condition number must exceed this for
// the pose (and its covariance) to count as determined.
constexpr double kMinInformationRcond = 1e-12;

std::string str(double v) { return std::to_string(v); }
std::string led_name(const LedObservation& o) { return "LED " + std::to_string(o.led.id); }

Pose2 to_pose(const State& s) { return Pose2{s[0], s[1], s[2], s[3]}; }

struct Problem {
  std::span<const LedObservation> observations;
  const std::optional<YawMeasurement>& yaw_prior;
  const CameraModel& camera;
  const Mount& mount;
  const MultiLedOptions& options;
  Eigen::Vector3d normal_cam;  // the discs' normal in the camera frame

  int residuals_per_led() const { return options.use_diameters ? 3 : 2; }
  int residual_count() const {
    return static_cast<int>(observations.size()) * residuals_per_led() + (yaw_prior ? 1 : 0) +
           (options.floor ? 1 : 0);
  }
};

// Whitened residuals (u, v, diameter) of one LED at state s and, when
// jacobian is given, their derivatives by x, y, z, yaw. false when the LED
// would be behind the camera or outside the lens model from this state.
//
// The chain: base_link at the LED's exposure is T_i = T + Rz(yaw) t_o,
// yaw_i = yaw + yaw_o (t_o, yaw_o from frame_to_observation); the LED in
// that base_link is p_base = Rz(yaw_i)^T (L - T_i), in the camera
// p_cam = R_m^T (p_base - t_m); then the lens and the disc-size model of
// predicted_diameter_px. Analytic, because this runs for every LED in every
// iteration and finite differences would cost nine predictions instead of one.
bool led_residual(const Problem& p, const State& s, const LedObservation& o, Eigen::Vector3d* residual,
                  Eigen::Matrix<double, 3, 4>* jacobian) {
  const Pose2& m = o.frame_to_observation;
  const double c = std::cos(s[3]), sn = std::sin(s[3]);
  const Eigen::Vector3d t_i(s[0] + c * m.x_m - sn * m.y_m, s[1] + sn * m.x_m + c * m.y_m, s[2] + m.z_m);
  const double ci = std::cos(s[3] + m.yaw_rad), si = std::sin(s[3] + m.yaw_rad);
  Eigen::Matrix3d to_base;  // Rz(yaw_i)^T
  to_base << ci, si, 0.0, -si, ci, 0.0, 0.0, 0.0, 1.0;
  const Eigen::Vector3d p_base = to_base * (o.led.position_m - t_i);
  const Eigen::Matrix3d to_cam = p.mount.rotation.transpose();
  const Eigen::Vector3d p_cam = to_cam * (p_base - p.mount.translation_m);
  if (!(p_cam.z() > 0.0)) return false;

  const double inv_z = 1.0 / p_cam.z();
  const Eigen::Vector2d xn = p_cam.head<2>() * inv_z;
  const Eigen::Matrix2d lens = distortion_jacobian(p.camera, xn);
  const double det = lens.determinant();
  if (!(det > 0.0)) return false;
  const double view = p.normal_cam.dot(Eigen::Vector3d(xn.x(), xn.y(), 1.0));
  const double focal2 = p.camera.fx_px * p.camera.fy_px;
  const double diameter_px = o.led.diameter_m * std::sqrt(focal2 * det * std::abs(view)) * inv_z;
  const Eigen::Vector2d centre_px = distort_to_pixel(p.camera, xn);
  const Eigen::Vector3d inv_sigma(1.0 / o.centre_sigma_px, 1.0 / o.centre_sigma_px, 1.0 / o.diameter_sigma_px);
  *residual = Eigen::Vector3d(centre_px.x() - o.u_px, centre_px.y() - o.v_px, diameter_px - o.diameter_px)
                  .cwiseProduct(inv_sigma);
  if (jacobian == nullptr) return true;

  // d(xn)/d(p_cam) of the perspective division.
  Eigen::Matrix<double, 2, 3> dxn;
  dxn << inv_z, 0.0, -xn.x() * inv_z, 0.0, inv_z, -xn.y() * inv_z;
  Eigen::Matrix<double, 3, 3> d_measure;  // d(u, v, diameter)/d(p_cam)
  d_measure.topRows<2>() = Eigen::Vector2d(p.camera.fx_px, p.camera.fy_px).asDiagonal() * lens * dxn;
  // The lens determinant's slope needs second derivatives of the
  // distortion; a central difference of the closed-form Jacobian is exact
  // enough (its error is far below the measurement noise it weighs).
  Eigen::RowVector2d d_det;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d h = Eigen::Vector2d::Zero();
    h[k] = kLensStep;
    d_det[k] = (distortion_jacobian(p.camera, xn + h).determinant() -
                distortion_jacobian(p.camera, xn - h).determinant()) /
               (2.0 * kLensStep);
  }
  const Eigen::RowVector3d d_log_diameter = (0.5 / det) * d_det * dxn +
                                            (0.5 / view) * p.normal_cam.head<2>().transpose() * dxn -
                                            Eigen::RowVector3d(0.0, 0.0, inv_z);
  d_measure.row(2) = diameter_px * d_log_diameter;

  // d(p_cam)/d(x, y, z) and d(p_cam)/d(yaw), with S the generator of yaw
  // (S v = (-v.y, v.x, 0)): d(p_base)/d(yaw) = -S (p_base + Rz(-yaw_o) t_o).
  Eigen::Matrix<double, 3, 4> d_cam;
  d_cam.leftCols<3>() = -to_cam * to_base;
  const double co = std::cos(m.yaw_rad), so = std::sin(m.yaw_rad);
  const Eigen::Vector2d lever(p_base.x() + co * m.x_m + so * m.y_m, p_base.y() - so * m.x_m + co * m.y_m);
  d_cam.col(3) = to_cam * Eigen::Vector3d(lever.y(), -lever.x(), 0.0);
  *jacobian = inv_sigma.asDiagonal() * d_measure * d_cam;
  return true;
}

// Sum of squared whitened residuals; nullopt if any LED is unpredictable.
std::optional<double> cost_at(const Problem& p, const State& s) {
  const int n = p.residuals_per_led();
  double cost = 0.0;
  Eigen::Vector3d r;
  for (const LedObservation& o : p.observations) {
    if (!led_residual(p, s, o, &r, nullptr)) return std::nullopt;
    cost += r.head(n).squaredNorm();
  }
  if (p.yaw_prior) cost += std::pow(wrap_angle_rad(s[3] - p.yaw_prior->yaw_rad) / p.yaw_prior->sigma_rad, 2);
  if (p.options.floor) cost += std::pow((s[2] - p.options.floor->z_m) / p.options.floor->sigma_m, 2);
  return cost;
}

// The normal equations J^T J and J^T r of the whitened residuals at s.
struct Linearization {
  Eigen::Matrix4d information = Eigen::Matrix4d::Zero();
  Eigen::Vector4d gradient = Eigen::Vector4d::Zero();
  double cost = 0.0;
};

std::optional<Linearization> linearize(const Problem& p, const State& s) {
  const int n = p.residuals_per_led();
  Linearization lin;
  Eigen::Vector3d r;
  Eigen::Matrix<double, 3, 4> j;
  for (const LedObservation& o : p.observations) {
    if (!led_residual(p, s, o, &r, &j)) return std::nullopt;
    lin.information += j.topRows(n).transpose() * j.topRows(n);
    lin.gradient += j.topRows(n).transpose() * r.head(n);
    lin.cost += r.head(n).squaredNorm();
  }
  if (p.yaw_prior) {
    const double w = 1.0 / p.yaw_prior->sigma_rad;
    const double r_yaw = wrap_angle_rad(s[3] - p.yaw_prior->yaw_rad) * w;
    lin.information(3, 3) += w * w;
    lin.gradient[3] += w * r_yaw;
    lin.cost += r_yaw * r_yaw;
  }
  if (p.options.floor) {
    const double w = 1.0 / p.options.floor->sigma_m;
    const double r_z = (s[2] - p.options.floor->z_m) * w;
    lin.information(2, 2) += w * w;
    lin.gradient[2] += w * r_z;
    lin.cost += r_z * r_z;
  }
  return lin;
}

// Closed form from each LED's camera-frame position (depth from its disc's
// size): the horizontal offsets to the LEDs, expressed in base_link at the
// frame time, are a rotation and translation of their map positions. The
// yaw is the 2-D Procrustes angle between the two point sets.
Expected<State> initial_state(const Problem& p) {
  const Eigen::Vector3d& normal = p.normal_cam;
  const std::size_t n = p.observations.size();
  Eigen::Vector3d map_mean = Eigen::Vector3d::Zero(), base_mean = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kMaxObservationsPerFrame> in_base;
  for (std::size_t i = 0; i < n; ++i) {
    const LedObservation& o = p.observations[i];
    Eigen::Vector3d ray;
    ray << undistort_pixel(p.camera, Eigen::Vector2d(o.u_px, o.v_px)), 1.0;
    const double det = distortion_jacobian(p.camera, ray.head<2>()).determinant();
    const double view = std::abs(normal.dot(ray));
    if (!(det > 0.0) || view / ray.norm() < kMinDiscViewCosine) {
      return make_error(ErrorCode::kNoSolution,
                        led_name(o) + " at (" + str(o.u_px) + ", " + str(o.v_px) +
                            ") px is seen edge-on or outside the lens model: no depth from its size");
    }
    const double depth_m = o.led.diameter_m * std::sqrt(p.camera.fx_px * p.camera.fy_px * det * view) / o.diameter_px;
    const Eigen::Vector3d b = p.mount.rotation * (depth_m * ray) + p.mount.translation_m;
    // Into base_link at the frame time through the odometry between the two.
    const Pose2& m = o.frame_to_observation;
    const double c = std::cos(m.yaw_rad), s = std::sin(m.yaw_rad);
    in_base[i] = Eigen::Vector3d(m.x_m + c * b.x() - s * b.y(), m.y_m + s * b.x() + c * b.y(), m.z_m + b.z());
    map_mean += o.led.position_m;
    base_mean += in_base[i];
  }
  map_mean /= static_cast<double>(n);
  base_mean /= static_cast<double>(n);

  double spread_m2 = 0.0, dot = 0.0, cross = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = (p.observations[i].led.position_m - map_mean).head<2>();
    const Eigen::Vector2d b = (in_base[i] - base_mean).head<2>();
    spread_m2 += a.squaredNorm();
    dot += b.dot(a);
    cross += b.x() * a.y() - b.y() * a.x();
  }
  double yaw = 0.0;
  if (spread_m2 >= kMinHorizontalSpreadM * kMinHorizontalSpreadM) {
    yaw = std::atan2(cross, dot);
  } else if (p.yaw_prior) {
    yaw = p.yaw_prior->yaw_rad;
  } else {
    return make_error(ErrorCode::kNoSolution, "the " + std::to_string(n) +
                                                  " LEDs lie at one horizontal position (spread " +
                                                  str(std::sqrt(spread_m2)) + " m): yaw undetermined without a prior");
  }
  const double c = std::cos(yaw), s = std::sin(yaw);
  return State(map_mean.x() - (c * base_mean.x() - s * base_mean.y()),
               map_mean.y() - (s * base_mean.x() + c * base_mean.y()), map_mean.z() - base_mean.z(), yaw);
}

Status validate_inputs(const Problem& p) {
  if (p.observations.size() < 2) {
    return make_error(ErrorCode::kInvalidArgument, "multi-LED solve needs at least 2 LEDs, got " +
                                                       std::to_string(p.observations.size()));
  }
  if (p.observations.size() > kMaxObservationsPerFrame) {
    return make_error(ErrorCode::kLimitExceeded, std::to_string(p.observations.size()) +
                                                     " LEDs in one frame, more than " +
                                                     std::to_string(kMaxObservationsPerFrame));
  }
  if (Status s = validate(p.camera); !s.ok()) return s;
  if (Status s = validate(p.mount); !s.ok()) return s;
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    if (Status s = validate(p.observations[i], p.camera); !s.ok()) return s;
    for (std::size_t j = 0; j < i; ++j) {
      if (p.observations[j].led.id == p.observations[i].led.id) {
        return make_error(ErrorCode::kInvalidArgument,
                          led_name(p.observations[i]) + " is observed twice in one frame (observations " +
                              std::to_string(j) + " and " + std::to_string(i) + ")");
      }
    }
  }
  if (p.yaw_prior) {
    if (Status s = validate(*p.yaw_prior); !s.ok()) return s;
  }
  if (p.options.floor) {
    if (Status s = validate(*p.options.floor); !s.ok()) return s;
  }
  if (p.options.max_iterations < 1 || !(p.options.step_tolerance > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "max_iterations " + std::to_string(p.options.max_iterations) + " / step_tolerance " +
                          str(p.options.step_tolerance) + " must be positive");
  }
  return Status::Ok();
}

}  // namespace

Expected<PoseFix> solve_multi_led(std::span<const LedObservation> observations,
                                  const std::optional<YawMeasurement>& yaw_prior, const CameraModel& camera,
                                  const Mount& mount, const MultiLedOptions& options) {
  const Problem problem{observations, yaw_prior, camera, mount, options, disc_normal_in_camera(mount)};
  if (Status s = validate_inputs(problem); !s.ok()) return s.error();

  auto initial = initial_state(problem);
  if (!initial) return initial.error();
  State state = *initial;
  auto lin = linearize(problem, state);
  if (!lin) {
    return make_error(ErrorCode::kNoSolution,
                      "an LED is behind the camera or outside the lens model at the initial pose");
  }

  double damping = kInitialDamping;
  int iterations = 0;
  while (iterations < options.max_iterations) {
    ++iterations;
    Eigen::Matrix4d damped = lin->information;
    damped.diagonal() *= 1.0 + damping;
    const State step = damped.ldlt().solve(-lin->gradient);
    if (!step.allFinite()) break;
    if (step.norm() < options.step_tolerance) break;
    const State candidate = state + step;
    const auto cost = cost_at(problem, candidate);
    if (cost && *cost <= lin->cost) {
      auto next = linearize(problem, candidate);
      if (!next) break;
      const double decrease = lin->cost - *cost;
      state = candidate;
      lin = std::move(next);
      damping = std::max(kMinDamping, damping * 0.1);
      if (decrease <= kConvergedCostFraction * *cost) break;
    } else if (cost && *cost - lin->cost <= kConvergedCostFraction * lin->cost) {
      break;  // at the minimum: what is left is rounding in the cost
    } else {
      damping *= 10.0;
      if (damping > kMaxDamping) break;
    }
  }
  state[3] = wrap_angle_rad(state[3]);

  const Eigen::LLT<Eigen::Matrix4d> information(lin->information);
  const double rcond = information.info() == Eigen::Success ? information.rcond() : 0.0;
  if (!(rcond > kMinInformationRcond)) {
    return make_error(ErrorCode::kNoSolution, "the " + std::to_string(observations.size()) +
                                                  " LEDs leave the pose undetermined (information matrix "
                                                  "reciprocal condition " +
                                                  str(rcond) + ")");
  }
  const Eigen::Matrix4d covariance = information.solve(Eigen::Matrix4d::Identity());

  double centre_sq_px = 0.0;
  for (const LedObservation& o : observations) {
    Eigen::Vector3d r;
    if (!led_residual(problem, state, o, &r, nullptr)) {
      return make_error(ErrorCode::kInternal, "solution lost " + led_name(o) + " after converging");
    }
    centre_sq_px += r.head<2>().squaredNorm() * o.centre_sigma_px * o.centre_sigma_px;
  }

  PoseFix fix;
  fix.pose = to_pose(state);
  fix.covariance = covariance_from_xyz_yaw(covariance);
  fix.led_ids.reserve(observations.size());
  for (const LedObservation& o : observations) fix.led_ids.push_back(o.led.id);
  fix.residual_rms_px = std::sqrt(centre_sq_px / static_cast<double>(observations.size()));
  fix.yaw_estimated = true;
  fix.iterations = iterations;
  fix.chi_square = lin->cost;
  fix.degrees_of_freedom = problem.residual_count() - 4;
  return fix;
}

}  // namespace vlp
