#pragma once
// Choosing LED frequencies a rolling-shutter camera can tell apart (the
// calibration paper, 3.2): each period is a whole number of sensor rows, so
// every frame shows the same stripe height whatever the phase, and the
// periods are spread as far apart as the frequency range allows.

#include <cstddef>
#include <span>
#include <vector>

#include "core/expected.h"
#include "core/led_map.h"

namespace vlp {

inline constexpr std::size_t kMaxPlannedFrequencies = 1024;
// One bright and one dark row per period at least, or there are no stripes.
inline constexpr int kMinPeriodRows = 2;

struct FrequencyPlan {
  double line_time_s = 0.0;
  // Ordered by increasing frequency (decreasing period).
  std::vector<int> period_rows;
  std::vector<double> frequencies_hz;  // 1 / (period_rows * line_time_s)
  // Smallest gap between neighbouring periods, and between neighbouring
  // frequencies (for equal row gaps, between the two lowest: the Hz gap of a
  // row shrinks as the period grows); 0 for a single frequency.
  int min_separation_rows = 0;
  double min_separation_hz = 0.0;
};

// `count` frequencies in [min_frequency_hz, max_frequency_hz] whose periods
// are integer multiples of line_time_s, maximising the smallest gap between
// periods and spreading the rest of the range evenly (the shortest and
// longest usable periods are always used when count >= 2). Errors: bad
// arguments, or more frequencies than whole-row periods in the range.
Expected<FrequencyPlan> plan_frequencies(std::size_t count, double min_frequency_hz, double max_frequency_hz,
                                         double line_time_s);

// The largest symmetric decoder tolerance, in Hz, for which no measured
// frequency can be within tolerance of two of these frequencies: half the
// smallest gap between any two. Errors: fewer than two, non-finite or
// non-positive values, or two equal frequencies.
Expected<double> separating_tolerance_hz(std::span<const double> frequencies_hz);
Expected<double> separating_tolerance_hz(const FrequencyPlan& plan);
// For a map: only LEDs within same_view_distance_m of each other
// (horizontally) can be confused, so only their gaps count. When no two LEDs
// share a view, max_tolerance_hz. Errors: bad arguments, or two LEDs in one
// view with equal frequencies.
Expected<double> separating_tolerance_hz(const LedMap& map, double same_view_distance_m,
                                         double max_tolerance_hz);

}  // namespace vlp
