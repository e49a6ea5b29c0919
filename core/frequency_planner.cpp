#include "core/frequency_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/camera_model.h"

namespace vlp {
namespace {

// A frequency range bound that is an exact whole-row frequency must count as
// inside the range despite rounding in 1 / (f * line_time).
constexpr double kRowRoundingSlack = 1e-9;

std::string str(double v) { return std::to_string(v); }

Status validate_frequency(double f_hz, const char* name) {
  if (!std::isfinite(f_hz) || f_hz < kMinLedFrequencyHz || f_hz > kMaxLedFrequencyHz) {
    return make_error(ErrorCode::kInvalidArgument, std::string(name) + " " + str(f_hz) + " Hz outside " +
                                                       str(kMinLedFrequencyHz) + ".." + str(kMaxLedFrequencyHz));
  }
  return Status::Ok();
}

}  // namespace

Expected<FrequencyPlan> plan_frequencies(std::size_t count, double min_frequency_hz, double max_frequency_hz,
                                         double line_time_s) {
  if (count == 0 || count > kMaxPlannedFrequencies) {
    return make_error(ErrorCode::kInvalidArgument, "frequency count " + std::to_string(count) + " outside 1.." +
                                                       std::to_string(kMaxPlannedFrequencies));
  }
  if (Status s = validate_frequency(min_frequency_hz, "min_frequency_hz"); !s.ok()) return s.error();
  if (Status s = validate_frequency(max_frequency_hz, "max_frequency_hz"); !s.ok()) return s.error();
  if (min_frequency_hz >= max_frequency_hz) {
    return make_error(ErrorCode::kInvalidArgument, "min_frequency_hz " + str(min_frequency_hz) +
                                                       " is not below max_frequency_hz " + str(max_frequency_hz));
  }
  if (!std::isfinite(line_time_s) || line_time_s < kMinLineTimeS || line_time_s > kMaxLineTimeS) {
    return make_error(ErrorCode::kInvalidArgument, "line_time_s " + str(line_time_s) + " outside " +
                                                       str(kMinLineTimeS) + ".." + str(kMaxLineTimeS));
  }

  // Shortest and longest whole-row periods whose frequencies lie in range.
  const double shortest = 1.0 / (max_frequency_hz * line_time_s);
  const double longest = 1.0 / (min_frequency_hz * line_time_s);
  const long min_rows =
      std::max<long>(kMinPeriodRows, static_cast<long>(std::ceil(shortest * (1.0 - kRowRoundingSlack))));
  const long max_rows = static_cast<long>(std::floor(longest * (1.0 + kRowRoundingSlack)));
  const long available = max_rows >= min_rows ? max_rows - min_rows + 1 : 0;
  if (static_cast<long>(count) > available) {
    return make_error(ErrorCode::kNoSolution,
                      std::to_string(count) + " frequencies do not fit in " + str(min_frequency_hz) + ".." +
                          str(max_frequency_hz) + " Hz at line time " + str(line_time_s) + " s: only " +
                          std::to_string(available) + " whole-row periods (" + std::to_string(min_rows) + ".." +
                          std::to_string(max_rows) + " rows, at least " + std::to_string(kMinPeriodRows) + ")");
  }

  FrequencyPlan plan;
  plan.line_time_s = line_time_s;
  plan.period_rows.reserve(count);
  if (count == 1) {
    plan.period_rows.push_back(static_cast<int>((min_rows + max_rows) / 2));
  } else {
    // Rounding i * span / (count - 1) makes every gap floor or ceil of the
    // even spacing: the smallest gap is the largest any choice can have, and
    // the larger gaps are spread over the range rather than bunched.
    const long span = max_rows - min_rows;
    const long steps = static_cast<long>(count) - 1;
    for (long i = steps; i >= 0; --i) {
      plan.period_rows.push_back(static_cast<int>(min_rows + (2 * i * span + steps) / (2 * steps)));
    }
  }
  plan.frequencies_hz.reserve(count);
  for (const int rows : plan.period_rows) plan.frequencies_hz.push_back(1.0 / (rows * line_time_s));
  if (count >= 2) {
    plan.min_separation_rows = std::numeric_limits<int>::max();
    plan.min_separation_hz = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < count; ++i) {
      plan.min_separation_rows = std::min(plan.min_separation_rows, plan.period_rows[i - 1] - plan.period_rows[i]);
      plan.min_separation_hz =
          std::min(plan.min_separation_hz, plan.frequencies_hz[i] - plan.frequencies_hz[i - 1]);
    }
  }
  return plan;
}

Expected<double> separating_tolerance_hz(std::span<const double> frequencies_hz) {
  if (frequencies_hz.size() < 2) {
    return make_error(ErrorCode::kInvalidArgument, "a separating tolerance needs at least 2 frequencies, got " +
                                                       std::to_string(frequencies_hz.size()));
  }
  if (frequencies_hz.size() > kMaxLedsPerMap) {
    return make_error(ErrorCode::kLimitExceeded, std::to_string(frequencies_hz.size()) +
                                                     " frequencies, more than " + std::to_string(kMaxLedsPerMap));
  }
  for (const double f : frequencies_hz) {
    if (!std::isfinite(f) || f <= 0.0) {
      return make_error(ErrorCode::kInvalidArgument, "frequency " + str(f) + " Hz is not positive and finite");
    }
  }
  std::vector<double> sorted(frequencies_hz.begin(), frequencies_hz.end());
  std::sort(sorted.begin(), sorted.end());
  double min_gap_hz = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    const double gap = sorted[i] - sorted[i - 1];
    if (gap <= 0.0) {
      return make_error(ErrorCode::kInvalidArgument,
                        "frequency " + str(sorted[i]) + " Hz appears twice: no tolerance separates it");
    }
    min_gap_hz = std::min(min_gap_hz, gap);
  }
  return 0.5 * min_gap_hz;
}

Expected<double> separating_tolerance_hz(const FrequencyPlan& plan) {
  return separating_tolerance_hz(std::span<const double>(plan.frequencies_hz));
}

Expected<double> separating_tolerance_hz(const LedMap& map, double same_view_distance_m, double max_tolerance_hz) {
  if (!std::isfinite(same_view_distance_m) || same_view_distance_m < 0.0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "same_view_distance_m " + str(same_view_distance_m) + " is not a distance");
  }
  if (!std::isfinite(max_tolerance_hz) || max_tolerance_hz <= 0.0) {
    return make_error(ErrorCode::kInvalidArgument, "max_tolerance_hz " + str(max_tolerance_hz) + " is not positive");
  }
  if (map.leds.size() > kMaxLedsPerMap) {
    return make_error(ErrorCode::kLimitExceeded,
                      "map has " + std::to_string(map.leds.size()) + " LEDs, more than " +
                          std::to_string(kMaxLedsPerMap));
  }
  for (const Led& led : map.leds) {
    if (!led.position_m.allFinite() || !std::isfinite(led.frequency_hz)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "LED " + std::to_string(led.id) + " has a non-finite position or frequency");
    }
  }
  // Same x sweep as map validation: only LEDs close in x can share a view.
  std::vector<std::size_t> order(map.leds.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return map.leds[a].position_m.x() < map.leds[b].position_m.x(); });
  double tolerance_hz = max_tolerance_hz;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Led& a = map.leds[order[i]];
    for (std::size_t j = i + 1; j < order.size(); ++j) {
      const Led& b = map.leds[order[j]];
      if (b.position_m.x() - a.position_m.x() >= same_view_distance_m) break;
      if ((b.position_m.head<2>() - a.position_m.head<2>()).norm() >= same_view_distance_m) continue;
      const double gap_hz = std::abs(b.frequency_hz - a.frequency_hz);
      if (gap_hz == 0.0) {
        return make_error(ErrorCode::kInvalidArgument, "LEDs " + std::to_string(a.id) + " and " +
                                                           std::to_string(b.id) + " share one view and " +
                                                           str(a.frequency_hz) + " Hz");
      }
      tolerance_hz = std::min(tolerance_hz, 0.5 * gap_hz);
    }
  }
  return tolerance_hz;
}

}  // namespace vlp
