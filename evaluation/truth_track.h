#pragma once
// Ground truth (truth.csv) as a function of time: base_link in map,
// interpolated linearly in x, y, z and along the shorter arc in yaw.

#include <optional>
#include <span>
#include <vector>

#include "core/pose.h"
#include "recording/recording_types.h"

namespace vlp::evaluation {

class TruthTrack {
 public:
  // `rows` in increasing t_ns, as the recording reader guarantees.
  explicit TruthTrack(std::span<const PoseRow> rows);

  bool empty() const { return rows_.empty(); }
  // Truth at t_ns; nullopt outside [first, last] extended by max_outside_ns
  // (the nearest row is used there: a stationary truth sampled once per stop
  // still scores the frames just after it).
  std::optional<Pose2> at(TimeNs t_ns, TimeNs max_outside_ns = 0) const;

 private:
  std::vector<PoseRow> rows_;
};

}  // namespace vlp::evaluation
