#include "sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace vlp::sim {
namespace {

// How long speed and yaw-rate changes take: gentle enough for a real base
// (peak acceleration pi/2 * 0.8 m/s / 1 s = 1.3 m/s^2).
constexpr double kSpeedRampS = 1.0;
constexpr double kTurnRampS = 0.5;
constexpr double kArcRampS = 0.3;

// Exact pose after holding a twist for dt_s from (x, y, yaw).
void advance(double& x, double& y, double& yaw, const Twist& twist, double dt_s) {
  const double dyaw = twist.w_radps * dt_s;
  if (std::abs(dyaw) < 1e-9) {
    // Second-order arc for a vanishing turn avoids dividing by ~0.
    const double mid = yaw + 0.5 * dyaw;
    x += twist.v_mps * dt_s * std::cos(mid);
    y += twist.v_mps * dt_s * std::sin(mid);
  } else {
    const double radius = twist.v_mps / twist.w_radps;
    x += radius * (std::sin(yaw + dyaw) - std::sin(yaw));
    y -= radius * (std::cos(yaw + dyaw) - std::cos(yaw));
  }
  yaw += dyaw;
}

double raised_cosine(double from, double to, double u) {
  return from + (to - from) * 0.5 * (1.0 - std::cos(std::numbers::pi * std::clamp(u, 0.0, 1.0)));
}

}  // namespace

Pose2 Trajectory::pose_at(double t_s) const {
  if (states_.empty()) return {};
  const double steps = std::clamp(t_s / kStepS, 0.0, static_cast<double>(twists_.size()));
  const auto k = std::min(static_cast<std::size_t>(steps), twists_.size());
  State s = states_[k];
  if (k < twists_.size()) advance(s.x_m, s.y_m, s.yaw_rad, twists_[k], (steps - static_cast<double>(k)) * kStepS);
  return Pose2{s.x_m, s.y_m, z_m_, wrap_angle_rad(s.yaw_rad)};
}

Twist Trajectory::twist_at(double t_s) const {
  if (twists_.empty() || t_s < 0.0) return {};
  const auto k = static_cast<std::size_t>(t_s / kStepS);
  return k < twists_.size() ? twists_[k] : Twist{};
}

TrajectoryBuilder::TrajectoryBuilder(const Pose2& start) {
  traj_.z_m_ = start.z_m;
  traj_.states_.push_back({start.x_m, start.y_m, start.yaw_rad});
}

Pose2 TrajectoryBuilder::pose() const {
  const auto& s = traj_.states_.back();
  return Pose2{s.x_m, s.y_m, traj_.z_m_, wrap_angle_rad(s.yaw_rad)};
}

bool TrajectoryBuilder::fail_if(bool condition, const std::string& message) {
  if (!status_.ok()) return true;
  if (condition) status_ = make_error(ErrorCode::kInvalidArgument, "trajectory: " + message);
  return !status_.ok();
}

void TrajectoryBuilder::push(const Twist& twist) {
  if (!status_.ok()) return;
  if (time_s() >= kMaxTrajectoryDurationS) {
    status_ = make_error(ErrorCode::kLimitExceeded,
                         "trajectory longer than " + std::to_string(kMaxTrajectoryDurationS) + " s");
    return;
  }
  Trajectory::State s = traj_.states_.back();
  advance(s.x_m, s.y_m, s.yaw_rad, twist, Trajectory::kStepS);
  traj_.twists_.push_back(twist);
  traj_.states_.push_back(s);
}

template <typename Emit>
void TrajectoryBuilder::pulse(double amount, double max_rate, double ramp_s, Emit emit) {
  const double total = std::abs(amount);
  if (total == 0.0) return;
  // Each raised-cosine ramp covers rate * ramp_s / 2.
  double rate = max_rate;
  double hold_s = total / rate - ramp_s;
  if (hold_s < 0.0) {
    rate = total / ramp_s;
    hold_s = 0.0;
  }
  const double duration_s = 2.0 * ramp_s + hold_s;
  const auto steps = static_cast<std::size_t>(std::max(1.0, std::round(duration_s / Trajectory::kStepS)));
  // Rescale so the discrete sum integrates to exactly `amount`.
  std::vector<double> profile(steps);
  double sum = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = (static_cast<double>(k) + 0.5) * duration_s / static_cast<double>(steps);
    double r = rate;
    if (t < ramp_s) r = raised_cosine(0.0, rate, t / ramp_s);
    if (t > duration_s - ramp_s) r = raised_cosine(0.0, rate, (duration_s - t) / ramp_s);
    profile[k] = r;
    sum += r * Trajectory::kStepS;
  }
  const double scale = amount / sum;
  for (double r : profile) emit(r * scale);
}

TrajectoryBuilder& TrajectoryBuilder::hold(double duration_s) {
  if (fail_if(!(duration_s >= 0.0) || !std::isfinite(duration_s),
              "hold duration " + std::to_string(duration_s) + " s is not a finite non-negative number"))
    return *this;
  if (fail_if(speed_mps_ != 0.0, "hold while driving at " + std::to_string(speed_mps_) + " m/s")) return *this;
  const auto steps = static_cast<std::size_t>(std::round(duration_s / Trajectory::kStepS));
  for (std::size_t k = 0; k < steps && status_.ok(); ++k) push({});
  return *this;
}

TrajectoryBuilder& TrajectoryBuilder::turn_by(double angle_rad, double max_rate_radps) {
  if (fail_if(!std::isfinite(angle_rad), "turn angle is not finite")) return *this;
  if (fail_if(!(max_rate_radps > 0.0 && max_rate_radps <= kMaxTurnRateRadps),
              "turn rate " + std::to_string(max_rate_radps) + " rad/s outside (0, " +
                  std::to_string(kMaxTurnRateRadps) + "]"))
    return *this;
  if (fail_if(speed_mps_ != 0.0, "turn in place while driving at " + std::to_string(speed_mps_) + " m/s"))
    return *this;
  pulse(angle_rad, max_rate_radps, kTurnRampS, [&](double w) { push({0.0, w}); });
  return *this;
}

TrajectoryBuilder& TrajectoryBuilder::turn_to(double yaw_rad, double max_rate_radps) {
  return turn_by(wrap_angle_rad(yaw_rad - pose().yaw_rad), max_rate_radps);
}

TrajectoryBuilder& TrajectoryBuilder::drive_to(double x_m, double y_m, double max_speed_mps,
                                               double max_rate_radps) {
  if (fail_if(!(max_speed_mps > 0.0 && max_speed_mps <= kMaxSpeedMps),
              "speed " + std::to_string(max_speed_mps) + " m/s outside (0, " + std::to_string(kMaxSpeedMps) + "]"))
    return *this;
  const Pose2 here = pose();
  const double dx = x_m - here.x_m, dy = y_m - here.y_m;
  const double distance_m = std::hypot(dx, dy);
  if (distance_m < 1e-6) return *this;
  turn_to(std::atan2(dy, dx), max_rate_radps);
  pulse(distance_m, max_speed_mps, kSpeedRampS, [&](double v) { push({v, 0.0}); });
  return *this;
}

TrajectoryBuilder& TrajectoryBuilder::change_speed(double target_mps, double duration_s) {
  if (fail_if(!(target_mps >= 0.0 && target_mps <= kMaxSpeedMps),
              "speed " + std::to_string(target_mps) + " m/s outside [0, " + std::to_string(kMaxSpeedMps) + "]"))
    return *this;
  if (fail_if(!(duration_s > 0.0) || !std::isfinite(duration_s),
              "speed change duration " + std::to_string(duration_s) + " s is not positive"))
    return *this;
  const double from = speed_mps_;
  const auto steps = static_cast<std::size_t>(std::max(1.0, std::round(duration_s / Trajectory::kStepS)));
  for (std::size_t k = 0; k < steps; ++k) {
    const double u = (static_cast<double>(k) + 0.5) / static_cast<double>(steps);
    push({raised_cosine(from, target_mps, u), 0.0});
  }
  speed_mps_ = target_mps;
  return *this;
}

TrajectoryBuilder& TrajectoryBuilder::straight(double distance_m) {
  if (fail_if(!(speed_mps_ > 0.0), "straight at speed 0: change_speed first")) return *this;
  if (fail_if(!(distance_m >= 0.0) || !std::isfinite(distance_m),
              "straight distance " + std::to_string(distance_m) + " m is not non-negative"))
    return *this;
  const auto steps = static_cast<std::size_t>(std::round(distance_m / (speed_mps_ * Trajectory::kStepS)));
  for (std::size_t k = 0; k < steps; ++k) push({speed_mps_, 0.0});
  return *this;
}

TrajectoryBuilder& TrajectoryBuilder::arc(double angle_rad, double radius_m) {
  if (fail_if(!(speed_mps_ > 0.0), "arc at speed 0: change_speed first")) return *this;
  if (fail_if(!(radius_m > 0.0) || !std::isfinite(radius_m),
              "arc radius " + std::to_string(radius_m) + " m is not positive"))
    return *this;
  const double rate = speed_mps_ / radius_m;
  if (fail_if(rate > kMaxTurnRateRadps, "arc of radius " + std::to_string(radius_m) + " m at " +
                                            std::to_string(speed_mps_) + " m/s turns faster than " +
                                            std::to_string(kMaxTurnRateRadps) + " rad/s"))
    return *this;
  const double v = speed_mps_;
  pulse(angle_rad, rate, kArcRampS, [&](double w) { push({v, w}); });
  return *this;
}

Expected<Trajectory> TrajectoryBuilder::build() const {
  if (!status_.ok()) return status_.error();
  if (traj_.twists_.empty()) return make_error(ErrorCode::kInvalidArgument, "trajectory: no motion commands");
  return traj_;
}

}  // namespace vlp::sim
