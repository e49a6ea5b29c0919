#include "evaluation/position_score.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

namespace vlp::evaluation {

const SourceScore* PositionScore::find(const std::string& source) const {
  for (const SourceScore& s : sources) {
    if (s.source == source) return &s;
  }
  return nullptr;
}

PositionScore score_positions(std::span<const PositionRow> positions, const TruthTrack& truth,
                              std::span<const TimeNs> frame_times, const PositionScoreOptions& options) {
  const std::set<TimeNs> frames(frame_times.begin(), frame_times.end());
  PositionScore score;
  score.frames = frames.size();

  TimeNs first_fix = std::numeric_limits<TimeNs>::max();
  for (const PositionRow& p : positions) first_fix = std::min(first_fix, p.t_ns);
  const auto frames_after = static_cast<std::size_t>(
      std::count_if(frames.begin(), frames.end(), [&](TimeNs t) { return t >= first_fix; }));

  auto score_one = [&](const std::string& name, bool all) {
    SourceScore s;
    s.source = name;
    std::vector<double> horizontal_cm, yaw_deg;
    std::set<TimeNs> covered;
    for (const PositionRow& p : positions) {
      if (!all && name != to_string(p.source)) continue;
      ++s.count;
      if (frames.count(p.t_ns) != 0) covered.insert(p.t_ns);
      const auto t = truth.at(p.t_ns, options.max_truth_outside_ns);
      if (!t) continue;
      ++s.scored;
      horizontal_cm.push_back(100.0 * std::hypot(p.x_m - t->x_m, p.y_m - t->y_m));
      yaw_deg.push_back(std::abs(wrap_angle_rad(p.yaw_rad - t->yaw_rad)) * 180.0 / std::numbers::pi);
    }
    s.coverage_after_first_fix =
        frames_after == 0 ? 0.0 : static_cast<double>(covered.size()) / static_cast<double>(frames_after);
    s.coverage = frames.empty() ? 0.0 : static_cast<double>(covered.size()) / static_cast<double>(frames.size());
    s.horizontal_error_cm = summarize(horizontal_cm);
    s.yaw_error_deg = summarize(yaw_deg);
    return s;
  };

  for (PositionSource src : {PositionSource::kVlp, PositionSource::kOdom, PositionSource::kFused}) {
    const bool present =
        std::any_of(positions.begin(), positions.end(), [&](const PositionRow& p) { return p.source == src; });
    if (present) score.sources.push_back(score_one(to_string(src), false));
  }
  score.sources.push_back(score_one("all", true));
  return score;
}

}  // namespace vlp::evaluation
