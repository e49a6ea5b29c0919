#include "calibration/pose_track.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace vlp::calibration {

Status PoseTrack::add(TimeNs t_ns, const Pose2& pose) {
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.z_m) ||
      !std::isfinite(pose.yaw_rad)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "SLAM pose at t_ns " + std::to_string(t_ns) + " has a non-finite value");
  }
  if (!poses_.empty() && t_ns <= poses_.back().t_ns) {
    return make_error(ErrorCode::kOutOfOrder, "SLAM pose at t_ns " + std::to_string(t_ns) +
                                                  " is not after the previous one at t_ns " +
                                                  std::to_string(poses_.back().t_ns));
  }
  if (poses_.size() >= kMaxTrackPoses) {
    return make_error(ErrorCode::kLimitExceeded,
                      "more than " + std::to_string(kMaxTrackPoses) + " SLAM poses in one survey");
  }
  poses_.push_back(TimedPose{t_ns, pose});
  return Status::Ok();
}

std::optional<Pose2> PoseTrack::at(TimeNs t_ns) const {
  if (poses_.empty() || t_ns < poses_.front().t_ns || t_ns > poses_.back().t_ns) return std::nullopt;
  const auto after = std::lower_bound(poses_.begin(), poses_.end(), t_ns,
                                      [](const TimedPose& p, TimeNs t) { return p.t_ns < t; });
  if (after->t_ns == t_ns) return after->pose;
  const TimedPose& b = *after;
  const TimedPose& a = *(after - 1);
  if (b.t_ns - a.t_ns > max_gap_ns_) return std::nullopt;
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  Pose2 p;
  p.x_m = a.pose.x_m + s * (b.pose.x_m - a.pose.x_m);
  p.y_m = a.pose.y_m + s * (b.pose.y_m - a.pose.y_m);
  p.z_m = a.pose.z_m + s * (b.pose.z_m - a.pose.z_m);
  p.yaw_rad = wrap_angle_rad(a.pose.yaw_rad + s * wrap_angle_rad(b.pose.yaw_rad - a.pose.yaw_rad));
  return p;
}

}  // namespace vlp::calibration
