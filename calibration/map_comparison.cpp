#include "calibration/map_comparison.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

namespace vlp::calibration {
namespace {

struct Pair {
  std::size_t s = 0, r = 0;
};

// Greedy one-to-one assignment of candidate pairs by increasing cost.
std::vector<Pair> assign(std::vector<std::tuple<double, std::size_t, std::size_t>> candidates, std::size_t ns,
                         std::size_t nr) {
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> s_used(ns, false), r_used(nr, false);
  std::vector<Pair> out;
  for (const auto& [cost, s, r] : candidates) {
    if (s_used[s] || r_used[r]) continue;
    s_used[s] = r_used[r] = true;
    out.push_back({s, r});
  }
  return out;
}

Expected<RigidTransform> fit(const LedMap& survey, const LedMap& reference, const std::vector<Pair>& pairs,
                             AlignmentKind kind) {
  std::vector<Eigen::Vector3d> from, to;
  for (const Pair& p : pairs) {
    from.push_back(survey.leds[p.s].position_m);
    to.push_back(reference.leds[p.r].position_m);
  }
  return fit_rigid_transform(from, to, kind);
}

}  // namespace

ErrorSummary summarize(const std::vector<double>& errors) {
  ErrorSummary s;
  s.count = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (double e : errors) {
    sum += std::abs(e);
    sq += e * e;
    s.max_abs = std::max(s.max_abs, std::abs(e));
  }
  s.mean_abs = sum / static_cast<double>(errors.size());
  s.rms = std::sqrt(sq / static_cast<double>(errors.size()));
  return s;
}

Expected<MapComparison> compare_maps(const LedMap& survey, const LedMap& reference, const ComparisonOptions& options) {
  if (survey.leds.empty() || reference.leds.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "cannot compare: the " +
                                                       std::string(survey.leds.empty() ? "surveyed" : "reference") +
                                                       " map has no LEDs");
  }
  if (!(options.frequency_tolerance_hz > 0.0) || !(options.max_match_distance_m > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "comparison tolerances must be positive (frequency " +
                                                       std::to_string(options.frequency_tolerance_hz) + " Hz, distance " +
                                                       std::to_string(options.max_match_distance_m) + " m)");
  }
  const std::size_t ns = survey.leds.size(), nr = reference.leds.size();
  auto freq_ok = [&](std::size_t s, std::size_t r) {
    return std::abs(survey.leds[s].frequency_hz - reference.leds[r].frequency_hz) <= options.frequency_tolerance_hz;
  };

  // Anchors: frequencies that pick exactly one LED on each side, matchable
  // before the frames are aligned.
  std::vector<int> s_count(ns, 0), r_count(nr, 0);
  for (std::size_t s = 0; s < ns; ++s)
    for (std::size_t r = 0; r < nr; ++r)
      if (freq_ok(s, r)) ++s_count[s], ++r_count[r];
  std::vector<Pair> anchors;
  for (std::size_t s = 0; s < ns; ++s)
    for (std::size_t r = 0; r < nr; ++r)
      if (freq_ok(s, r) && s_count[s] == 1 && r_count[r] == 1) anchors.push_back({s, r});

  MapComparison out;
  auto transform = fit(survey, reference, anchors, options.alignment);
  out.aligned = transform.ok();
  if (transform.ok()) out.survey_to_reference = *transform;

  // Every frequency-compatible pair, by distance after alignment; refit with
  // all matches and assign once more (the anchors may have been few).
  std::vector<Pair> pairs;
  for (int round = 0; round < 2; ++round) {
    std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;
    for (std::size_t s = 0; s < ns; ++s) {
      const Eigen::Vector3d p = out.survey_to_reference.apply(survey.leds[s].position_m);
      for (std::size_t r = 0; r < nr; ++r) {
        if (!freq_ok(s, r)) continue;
        const double d = (p - reference.leds[r].position_m).head<2>().norm();
        if (d <= options.max_match_distance_m) candidates.emplace_back(d, s, r);
      }
    }
    pairs = assign(std::move(candidates), ns, nr);
    if (auto refit = fit(survey, reference, pairs, options.alignment); refit.ok()) {
      out.survey_to_reference = *refit;
      out.aligned = true;
    }
  }
  std::sort(pairs.begin(), pairs.end(), [&](const Pair& a, const Pair& b) {
    return reference.leds[a.r].id < reference.leds[b.r].id;
  });

  std::vector<bool> s_matched(ns, false), r_matched(nr, false);
  std::vector<double> horizontal, vertical, frequency;
  for (const Pair& p : pairs) {
    s_matched[p.s] = r_matched[p.r] = true;
    const Led& sl = survey.leds[p.s];
    const Led& rl = reference.leds[p.r];
    LedMatch m;
    m.survey_id = sl.id;
    m.reference_id = rl.id;
    m.survey_frequency_hz = sl.frequency_hz;
    m.frequency_error_hz = sl.frequency_hz - rl.frequency_hz;
    m.aligned_survey_m = out.survey_to_reference.apply(sl.position_m);
    m.reference_m = rl.position_m;
    m.horizontal_error_m = (m.aligned_survey_m - m.reference_m).head<2>().norm();
    m.vertical_error_m = m.aligned_survey_m.z() - m.reference_m.z();
    horizontal.push_back(m.horizontal_error_m);
    vertical.push_back(m.vertical_error_m);
    frequency.push_back(m.frequency_error_hz);
    out.matches.push_back(m);
  }
  for (std::size_t s = 0; s < ns; ++s)
    if (!s_matched[s]) out.unmatched_survey_ids.push_back(survey.leds[s].id);
  for (std::size_t r = 0; r < nr; ++r)
    if (!r_matched[r]) out.unmatched_reference_ids.push_back(reference.leds[r].id);

  std::vector<double> distance;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    for (std::size_t j = i + 1; j < pairs.size(); ++j) {
      DistanceError d;
      d.reference_a = reference.leds[pairs[i].r].id;
      d.reference_b = reference.leds[pairs[j].r].id;
      d.reference_m = (reference.leds[pairs[i].r].position_m - reference.leds[pairs[j].r].position_m).head<2>().norm();
      d.survey_m = (survey.leds[pairs[i].s].position_m - survey.leds[pairs[j].s].position_m).head<2>().norm();
      d.error_m = d.survey_m - d.reference_m;
      distance.push_back(d.error_m);
      out.distances.push_back(d);
    }
  }
  out.position_error_m = summarize(horizontal);
  out.vertical_error_m = summarize(vertical);
  out.distance_error_m = summarize(distance);
  out.frequency_error_hz = summarize(frequency);
  return out;
}

}  // namespace vlp::calibration
