#pragma once
// The survey robot's trajectory from its own SLAM (slam.csv, or poses
// streamed to the server): base_link in the map frame at increasing times,
// interpolated to the instant each LED was exposed.
//
// Thread safety: a plain value; const methods may be called concurrently.

#include <cstddef>
#include <optional>
#include <vector>

#include "core/expected.h"
#include "core/pose.h"

namespace vlp::calibration {

// A survey of a large building at 100 Hz for a day stays well below this.
inline constexpr std::size_t kMaxTrackPoses = 20'000'000;
// Two consecutive poses further apart than this leave a hole: a light seen
// in it is not placed (SLAM lost, or the pose stream stalled).
inline constexpr TimeNs kDefaultMaxPoseGapNs = 500'000'000;

struct TimedPose {
  TimeNs t_ns = 0;
  Pose2 pose;  // base_link in map
};

class PoseTrack {
 public:
  explicit PoseTrack(TimeNs max_gap_ns = kDefaultMaxPoseGapNs) : max_gap_ns_(max_gap_ns) {}

  // Poses must come in strictly increasing t_ns (kOutOfOrder otherwise, naming
  // both times), with finite values (kInvalidArgument), at most kMaxTrackPoses.
  Status add(TimeNs t_ns, const Pose2& pose);

  // The pose at t_ns, linear in x y z and along the shorter arc in yaw;
  // nullopt outside [first, last] or inside a gap longer than max_gap_ns.
  std::optional<Pose2> at(TimeNs t_ns) const;

  bool empty() const { return poses_.empty(); }
  std::size_t size() const { return poses_.size(); }
  TimeNs first_t_ns() const { return poses_.empty() ? 0 : poses_.front().t_ns; }
  TimeNs last_t_ns() const { return poses_.empty() ? 0 : poses_.back().t_ns; }
  TimeNs max_gap_ns() const { return max_gap_ns_; }
  const std::vector<TimedPose>& poses() const { return poses_; }

 private:
  TimeNs max_gap_ns_;
  std::vector<TimedPose> poses_;
};

}  // namespace vlp::calibration
