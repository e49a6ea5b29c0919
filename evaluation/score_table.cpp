#include "evaluation/score_table.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace vlp::evaluation {
namespace {

// printf into a std::string; the attribute keeps the format checked.
__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  if (n < 0) return {};
  return std::string(buffer, std::min(static_cast<std::size_t>(n), sizeof(buffer) - 1));
}

}  // namespace

std::string format_position_table(const PositionScore& score) {
  std::string out = format("positions against truth (%zu frames)\n", score.frames);
  out += "source      count  scored  coverage  after_1st   mean_cm  median_cm  p90_cm   max_cm  yaw_mean_deg  yaw_p90_deg\n";
  for (const SourceScore& s : score.sources) {
    const ErrorStats& h = s.horizontal_error_cm;
    out += format("%-8s %8zu %7zu %8.1f%% %9.1f%% %9.3f %10.3f %7.3f %8.3f %13.3f %12.3f\n", s.source.c_str(), s.count,
                  s.scored, 100.0 * s.coverage, 100.0 * s.coverage_after_first_fix, h.mean, h.median, h.p90, h.max, s.yaw_error_deg.mean,
                  s.yaw_error_deg.p90);
  }
  return out;
}

std::string format_detection_table(const DetectionScore& score) {
  std::string out = format("detections: %zu rows, %zu modulated, %zu with an id\n", score.detections,
                           score.modulated, score.with_id);
  out += format("detections outside the image (or with a diameter outside (0, sensor width]): %zu\n",
                score.outside_image);
  if (score.truth_available) {
    out += format("ids: %zu correct, %zu wrong, %zu given to lights that are no LED; "
                  "LEDs fully in view identified: %zu of %zu\n",
                  score.correct_ids, score.wrong_ids, score.ids_on_non_leds, score.fully_in_view_identified,
                  score.fully_in_view);
    const ErrorStats& d = score.abs_depth_error_cm;
    out += format("depth from the diameter (%zu identified detections): |error| mean %.3f cm, median %.3f, "
                  "p90 %.3f, max %.3f; bias %+.3f cm\n",
                  d.count, d.mean, d.median, d.p90, d.max, score.depth_bias_cm);
  }
  out += "led_id  frequency_hz   count  median_err_hz  p90_err_hz  max_err_hz  in_view  identified\n";
  for (const LedFrequencyScore& l : score.per_led) {
    out += format("%6u %13.1f %7zu %14.2f %11.2f %11.2f %8zu %11zu\n", l.led_id, l.frequency_hz,
                  l.abs_error_hz.count, l.abs_error_hz.median, l.abs_error_hz.p90, l.abs_error_hz.max,
                  l.fully_in_view, l.fully_in_view_identified);
  }
  const ErrorStats& a = score.abs_frequency_error_hz;
  out += format("%6s %13s %7zu %14.2f %11.2f %11.2f %8zu %11zu\n", "all", "", a.count, a.median, a.p90, a.max,
                score.fully_in_view, score.fully_in_view_identified);
  return out;
}

}  // namespace vlp::evaluation
