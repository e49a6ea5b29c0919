#pragma once
// Scores positions (positions.csv) against ground truth (truth.csv): how
// many, how much of the recording they cover, and the horizontal and yaw
// errors, per source (vlp, odom, fused) and over all of them.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/pose.h"
#include "evaluation/error_stats.h"
#include "evaluation/truth_track.h"
#include "recording/recording_types.h"

namespace vlp::evaluation {

struct SourceScore {
  std::string source;  // "vlp", "odom", "fused" or "all"
  std::size_t count = 0;     // positions of this source
  std::size_t scored = 0;    // of which truth was available at their t_ns
  // Fraction of the recording's frames with at least one position of this
  // source at the frame's t_ns.
  double coverage = 0.0;
  // The same over the frames from the first position of any source on: no
  // position can exist before the first fix (odometry needs an anchor).
  double coverage_after_first_fix = 0.0;
  ErrorStats horizontal_error_cm;
  ErrorStats yaw_error_deg;
};

struct PositionScore {
  std::size_t frames = 0;            // distinct frame times in frames.csv
  std::vector<SourceScore> sources;  // each present source, then "all"

  const SourceScore* find(const std::string& source) const;
};

struct PositionScoreOptions {
  // A position this far outside truth's time span still takes the nearest
  // truth row (stationary scenarios may log truth once per stop).
  TimeNs max_truth_outside_ns = 50'000'000;
};

// `frame_times` are the t_ns of frames.csv (duplicates allowed).
PositionScore score_positions(std::span<const PositionRow> positions, const TruthTrack& truth,
                              std::span<const TimeNs> frame_times, const PositionScoreOptions& options = {});

}  // namespace vlp::evaluation
