#include "core/multi_led_solver.h"

#include <array>
#include <cmath>
#include <string>

#include <Eigen/Dense>

namespace vlp {
namespace {

// x, y, z, yaw of base_link in the map at the frame's t_ns.
using State = Eigen::Vector4d;

// Central-difference steps: the residuals are smooth at the scale of
// millimetres and milliradians, and rounding in ~1e3 px predictions stays
// below 1e-6 of the derivative at these steps.
constexpr double kJacobianStepM = 1e-6;
constexpr double kJacobianStepRad = 1e-6;
// Levenberg-Marquardt damping: start almost Gauss-Newton, give up when the
// damping has grown so large that steps no longer move the state.
constexpr double kInitialDamping = 1e-6;
constexpr double kMinDamping = 1e-12;
constexpr double kMaxDamping = 1e12;
// LEDs closer together than this horizontally cannot fix the yaw.
constexpr double kMinHorizontalSpreadM = 1e-3;
// The information matrix must be better conditioned than this for the pose
// (and its covariance) to count as determined.
constexpr double kMinInformationRatio = 1e-12;

std::string str(double v) { return std::to_string(v); }
std::string led_name(const LedObservation& o) { return "LED " + std::to_string(o.led.id); }

Pose2 to_pose(const State& s) { return Pose2{s[0], s[1], s[2], s[3]}; }

struct Problem {
  std::span<const LedObservation> observations;
  const std::optional<YawMeasurement>& yaw_prior;
  const CameraModel& camera;
  const Mount& mount;
  const MultiLedOptions& options;

  int residuals_per_led() const { return options.use_diameters ? 3 : 2; }
  int residual_count() const {
    return static_cast<int>(observations.size()) * residuals_per_led() + (yaw_prior ? 1 : 0) +
           (options.floor ? 1 : 0);
  }
};

// Unwhitened prediction errors (u, v, diameter) of one LED; nullopt when the
// LED would be behind the camera or outside the lens model from this state.
std::optional<Eigen::Vector3d> prediction_error(const Problem& p, const State& s, const LedObservation& o) {
  const auto predicted = predict_observation(p.camera, p.mount, compose(to_pose(s), o.frame_to_observation), o.led);
  if (!predicted) return std::nullopt;
  return Eigen::Vector3d(predicted->centre_px.x() - o.u_px, predicted->centre_px.y() - o.v_px,
                         predicted->diameter_px - o.diameter_px);
}

Eigen::Vector3d whiten(const Eigen::Vector3d& error, const LedObservation& o) {
  return {error.x() / o.centre_sigma_px, error.y() / o.centre_sigma_px, error.z() / o.diameter_sigma_px};
}

// Sum of squared whitened residuals; nullopt if any LED is unpredictable.
std::optional<double> cost_at(const Problem& p, const State& s) {
  const int n = p.residuals_per_led();
  double cost = 0.0;
  for (const LedObservation& o : p.observations) {
    const auto e = prediction_error(p, s, o);
    if (!e) return std::nullopt;
    cost += whiten(*e, o).head(n).squaredNorm();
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
  const double steps[4] = {kJacobianStepM, kJacobianStepM, kJacobianStepM, kJacobianStepRad};
  Linearization lin;
  for (const LedObservation& o : p.observations) {
    const auto e = prediction_error(p, s, o);
    if (!e) return std::nullopt;
    const Eigen::Vector3d r = whiten(*e, o);
    Eigen::Matrix<double, 3, 4> j;
    for (int k = 0; k < 4; ++k) {
      State plus = s, minus = s;
      plus[k] += steps[k];
      minus[k] -= steps[k];
      const auto ep = prediction_error(p, plus, o);
      const auto em = prediction_error(p, minus, o);
      if (!ep || !em) return std::nullopt;
      j.col(k) = whiten(*ep - *em, o) / (2.0 * steps[k]);
    }
    lin.information += j.topRows(n).transpose() * j.topRows(n);
    lin.gradient += j.topRows(n).transpose() * r.head(n);
    lin.cost += r.head(n).squaredNorm();
  }
  if (p.yaw_prior) {
    const double w = 1.0 / p.yaw_prior->sigma_rad;
    const double r = wrap_angle_rad(s[3] - p.yaw_prior->yaw_rad) * w;
    lin.information(3, 3) += w * w;
    lin.gradient[3] += w * r;
    lin.cost += r * r;
  }
  if (p.options.floor) {
    const double w = 1.0 / p.options.floor->sigma_m;
    const double r = (s[2] - p.options.floor->z_m) * w;
    lin.information(2, 2) += w * w;
    lin.gradient[2] += w * r;
    lin.cost += r * r;
  }
  return lin;
}

// Closed form from each LED's camera-frame position (depth from its disc's
// size): the horizontal offsets to the LEDs, expressed in base_link at the
// frame time, are a rotation and translation of their map positions. The
// yaw is the 2-D Procrustes angle between the two point sets.
Expected<State> initial_state(const Problem& p) {
  const Eigen::Vector3d normal = disc_normal_in_camera(p.mount);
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
  const Problem problem{observations, yaw_prior, camera, mount, options};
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
      state = candidate;
      lin = std::move(next);
      damping = std::max(kMinDamping, damping * 0.1);
    } else {
      damping *= 10.0;
      if (damping > kMaxDamping) break;
    }
  }
  state[3] = wrap_angle_rad(state[3]);

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(lin->information);
  const double max_eigen = eigen.eigenvalues().maxCoeff();
  const double min_eigen = eigen.eigenvalues().minCoeff();
  if (!(max_eigen > 0.0) || min_eigen <= kMinInformationRatio * max_eigen) {
    return make_error(ErrorCode::kNoSolution, "the " + std::to_string(observations.size()) +
                                                  " LEDs leave the pose undetermined (information eigenvalues " +
                                                  str(min_eigen) + " .. " + str(max_eigen) + ")");
  }
  const Eigen::Matrix4d covariance = eigen.eigenvectors() * eigen.eigenvalues().cwiseInverse().asDiagonal() *
                                     eigen.eigenvectors().transpose();

  double centre_sq_px = 0.0;
  for (const LedObservation& o : observations) {
    const auto e = prediction_error(problem, state, o);
    if (!e) return make_error(ErrorCode::kInternal, "solution lost " + led_name(o) + " after converging");
    centre_sq_px += e->head<2>().squaredNorm();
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
