#include "core/dead_reckoning.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/time_range.h"

namespace vlp {
namespace {

bool finite(const Pose2& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) && std::isfinite(p.yaw_rad);
}

// Constant speed and yaw rate for dt seconds from `start` (exact arc).
Pose2 integrate_twist(const Pose2& start, double v_mps, double w_rad_per_s, double dt_s) {
  const double dtheta = w_rad_per_s * dt_s;
  double dx = v_mps * dt_s, dy = 0.0;
  if (std::abs(dtheta) > 1e-9) {
    const double r = v_mps / w_rad_per_s;
    dx = r * std::sin(dtheta);
    dy = r * (1.0 - std::cos(dtheta));
  }
  return compose(start, Pose2{dx, dy, 0.0, dtheta});
}

}  // namespace

Status validate(const DeadReckoningConfig& c) {
  if (c.max_history < 2 || c.max_history > kMaxOdomHistory)
    return make_error(ErrorCode::kInvalidArgument, "dead reckoning max_history " + std::to_string(c.max_history) +
                                                       " is outside [2, " + std::to_string(kMaxOdomHistory) + "]");
  if (c.max_interpolation_gap_ns <= 0)
    return make_error(ErrorCode::kInvalidArgument, "dead reckoning max_interpolation_gap_ns " +
                                                       std::to_string(c.max_interpolation_gap_ns) + " must be > 0");
  if (c.max_extrapolation_ns < 0)
    return make_error(ErrorCode::kInvalidArgument, "dead reckoning max_extrapolation_ns " +
                                                       std::to_string(c.max_extrapolation_ns) + " must be >= 0");
  for (const auto& [name, v] : {std::pair{"translation_sigma_per_sqrt_m", c.translation_sigma_per_sqrt_m},
                                std::pair{"rotation_sigma_per_sqrt_rad", c.rotation_sigma_per_sqrt_rad},
                                std::pair{"yaw_sigma_per_sqrt_m", c.yaw_sigma_per_sqrt_m}}) {
    if (!std::isfinite(v) || v < 0.0)
      return make_error(ErrorCode::kInvalidArgument,
                        std::string("dead reckoning ") + name + " " + std::to_string(v) + " must be finite and >= 0");
  }
  return Status::Ok();
}

Expected<DeadReckoning> DeadReckoning::create(const DeadReckoningConfig& config) {
  if (Status s = validate(config); !s) return s.error();
  return DeadReckoning(config);
}

std::optional<TimeNs> DeadReckoning::newest_t_ns() const {
  if (history_.empty()) return std::nullopt;
  return history_.back().sample.t_ns;
}

std::optional<PoseEstimate> DeadReckoning::last_fix() const {
  if (!fix_) return std::nullopt;
  return fix_->fix;
}

Status DeadReckoning::add(const OdomSample& sample) {
  if (Status s = check_time_range("odometry sample", sample.t_ns); !s) return s;
  if (!finite(sample.pose_odom) || !std::isfinite(sample.forward_speed_mps) ||
      !std::isfinite(sample.yaw_rate_rad_per_s))
    return make_error(ErrorCode::kInvalidArgument,
                      "odometry sample at t_ns " + std::to_string(sample.t_ns) + " has a non-finite value (x " +
                          std::to_string(sample.pose_odom.x_m) + ", y " + std::to_string(sample.pose_odom.y_m) +
                          ", yaw " + std::to_string(sample.pose_odom.yaw_rad) + ", vx " +
                          std::to_string(sample.forward_speed_mps) + ", wz " +
                          std::to_string(sample.yaw_rate_rad_per_s) + ")");
  if (!history_.empty() && sample.t_ns < history_.back().sample.t_ns)
    return make_error(ErrorCode::kOutOfOrder, "odometry sample t_ns " + std::to_string(sample.t_ns) +
                                                  " is before the previous sample's " +
                                                  std::to_string(history_.back().sample.t_ns));
  Entry e{sample, 0.0, 0.0};
  e.sample.pose_odom.yaw_rad = wrap_angle_rad(e.sample.pose_odom.yaw_rad);
  if (!history_.empty() && sample.t_ns == history_.back().sample.t_ns) history_.pop_back();
  if (!history_.empty()) {
    const Entry& prev = history_.back();
    const double dx = e.sample.pose_odom.x_m - prev.sample.pose_odom.x_m;
    const double dy = e.sample.pose_odom.y_m - prev.sample.pose_odom.y_m;
    e.path_m = prev.path_m + std::hypot(dx, dy);
    e.turned_rad =
        prev.turned_rad + std::abs(wrap_angle_rad(e.sample.pose_odom.yaw_rad - prev.sample.pose_odom.yaw_rad));
  }
  history_.push_back(e);
  while (history_.size() > config_.max_history) history_.pop_front();
  return Status::Ok();
}

Expected<DeadReckoning::Cumulative> DeadReckoning::at(TimeNs t_ns) const {
  if (history_.empty())
    return make_error(ErrorCode::kNotFound, "no odometry sample for t_ns " + std::to_string(t_ns));
  const Entry& first = history_.front();
  const Entry& last = history_.back();
  if (t_ns < first.sample.t_ns)
    return make_error(ErrorCode::kNotFound, "t_ns " + std::to_string(t_ns) + " is before the oldest odometry sample " +
                                                std::to_string(first.sample.t_ns));
  if (t_ns >= last.sample.t_ns) {
    const TimeNs ahead = t_ns - last.sample.t_ns;
    if (ahead > config_.max_extrapolation_ns)
      return make_error(ErrorCode::kNotFound, "t_ns " + std::to_string(t_ns) + " is " + std::to_string(ahead) +
                                                  " ns after the newest odometry sample, beyond max_extrapolation_ns " +
                                                  std::to_string(config_.max_extrapolation_ns));
    const double dt_s = ns_to_s(ahead);
    const Pose2 p = integrate_twist(last.sample.pose_odom, last.sample.forward_speed_mps,
                                    last.sample.yaw_rate_rad_per_s, dt_s);
    return Cumulative{p, last.path_m + std::abs(last.sample.forward_speed_mps) * dt_s,
                      last.turned_rad + std::abs(last.sample.yaw_rate_rad_per_s) * dt_s};
  }
  const auto after = std::upper_bound(history_.begin(), history_.end(), t_ns,
                                      [](TimeNs v, const Entry& e) { return v < e.sample.t_ns; });
  const Entry& b = *after;
  const Entry& a = *(after - 1);
  if (b.sample.t_ns - a.sample.t_ns > config_.max_interpolation_gap_ns)
    return make_error(ErrorCode::kNotFound, "t_ns " + std::to_string(t_ns) + " lies in a gap of " +
                                                std::to_string(b.sample.t_ns - a.sample.t_ns) +
                                                " ns between odometry samples, beyond max_interpolation_gap_ns " +
                                                std::to_string(config_.max_interpolation_gap_ns));
  const double alpha =
      static_cast<double>(t_ns - a.sample.t_ns) / static_cast<double>(b.sample.t_ns - a.sample.t_ns);
  const Pose2& pa = a.sample.pose_odom;
  const Pose2& pb = b.sample.pose_odom;
  Pose2 p{pa.x_m + alpha * (pb.x_m - pa.x_m), pa.y_m + alpha * (pb.y_m - pa.y_m), pa.z_m + alpha * (pb.z_m - pa.z_m),
          wrap_angle_rad(pa.yaw_rad + alpha * wrap_angle_rad(pb.yaw_rad - pa.yaw_rad))};
  return Cumulative{p, a.path_m + alpha * (b.path_m - a.path_m),
                    a.turned_rad + alpha * (b.turned_rad - a.turned_rad)};
}

Expected<Pose2> DeadReckoning::odom_pose_at(TimeNs t_ns) const {
  auto c = at(t_ns);
  if (!c) return c.error();
  return c->pose;
}

Expected<Pose2> DeadReckoning::relative_motion(TimeNs from_t_ns, TimeNs to_t_ns) const {
  auto from = at(from_t_ns);
  if (!from) return from.error();
  auto to = at(to_t_ns);
  if (!to) return to.error();
  return compose(inverse(from->pose), to->pose);
}

Status DeadReckoning::set_fix(const PoseEstimate& fix) {
  if (!finite(fix.pose) || !fix.covariance.allFinite())
    return make_error(ErrorCode::kInvalidArgument,
                      "fix at t_ns " + std::to_string(fix.t_ns) + " has a non-finite pose or covariance");
  auto odom = at(fix.t_ns);
  if (!odom) return odom.error();
  fix_ = Anchor{fix, *odom};
  return Status::Ok();
}

Expected<PoseEstimate> DeadReckoning::predict(TimeNs t_ns) const {
  if (!fix_) return make_error(ErrorCode::kNotFound, "no VLP fix to carry forward to t_ns " + std::to_string(t_ns));
  auto now = at(t_ns);
  if (!now) return now.error();
  const Pose2 delta = compose(inverse(fix_->odom.pose), now->pose);
  const Pose2& f = fix_->fix.pose;

  PoseEstimate out;
  out.t_ns = t_ns;
  out.pose = compose(f, delta);
  out.pose.z_m = f.z_m;  // the floor is flat: odometry says nothing about height
  out.distance_since_fix_m = std::abs(now->path_m - fix_->odom.path_m);
  out.rotation_since_fix_rad = std::abs(now->turned_rad - fix_->odom.turned_rad);

  // First-order propagation of the fix's x, y, yaw through compose(F, delta):
  // d(pose)/d(F) = [[1, 0, -(s dx + c dy)], [0, 1, c dx - s dy], [0, 0, 1]].
  const double c = std::cos(f.yaw_rad), s = std::sin(f.yaw_rad);
  Covariance6 j = Covariance6::Identity();
  j(0, 5) = -(s * delta.x_m + c * delta.y_m);
  j(1, 5) = c * delta.x_m - s * delta.y_m;
  out.covariance = j * fix_->fix.covariance * j.transpose();
  const double d = out.distance_since_fix_m;
  const double var_xy = config_.translation_sigma_per_sqrt_m * config_.translation_sigma_per_sqrt_m * d;
  out.covariance(0, 0) += var_xy;
  out.covariance(1, 1) += var_xy;
  out.covariance(5, 5) += config_.rotation_sigma_per_sqrt_rad * config_.rotation_sigma_per_sqrt_rad *
                              out.rotation_since_fix_rad +
                          config_.yaw_sigma_per_sqrt_m * config_.yaw_sigma_per_sqrt_m * d;
  return out;
}

}  // namespace vlp
