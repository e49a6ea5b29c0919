#include "evaluation/truth_track.h"

#include <algorithm>

namespace vlp::evaluation {
namespace {

Pose2 to_pose(const PoseRow& r) { return Pose2{r.x_m, r.y_m, r.z_m, r.yaw_rad}; }

}  // namespace

TruthTrack::TruthTrack(std::span<const PoseRow> rows) : rows_(rows.begin(), rows.end()) {}

std::optional<Pose2> TruthTrack::at(TimeNs t_ns, TimeNs max_outside_ns) const {
  if (rows_.empty()) return std::nullopt;
  if (t_ns <= rows_.front().t_ns) {
    if (rows_.front().t_ns - t_ns > max_outside_ns) return std::nullopt;
    return to_pose(rows_.front());
  }
  if (t_ns >= rows_.back().t_ns) {
    if (t_ns - rows_.back().t_ns > max_outside_ns) return std::nullopt;
    return to_pose(rows_.back());
  }
  const auto after = std::upper_bound(rows_.begin(), rows_.end(), t_ns,
                                      [](TimeNs v, const PoseRow& r) { return v < r.t_ns; });
  const PoseRow& b = *after;
  const PoseRow& a = *(after - 1);
  if (a.t_ns == t_ns) return to_pose(a);
  const double f = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return Pose2{a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m), a.z_m + f * (b.z_m - a.z_m),
               wrap_angle_rad(a.yaw_rad + f * wrap_angle_rad(b.yaw_rad - a.yaw_rad))};
}

}  // namespace vlp::evaluation
