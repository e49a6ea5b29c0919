#include "evaluation/answer_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/pose.h"

namespace vlp::evaluation {
namespace {

std::string ids_text(const std::vector<std::uint32_t>& ids) {
  std::string out;
  for (std::uint32_t id : ids) out += (out.empty() ? "" : ";") + std::to_string(id);
  return out.empty() ? "-" : out;
}

}  // namespace

AnswerComparison compare_answers(std::span<const PositionRow> a, std::span<const PositionRow> b,
                                 const ComparisonTolerance& tolerance) {
  AnswerComparison c;
  c.rows_a = a.size();
  c.rows_b = b.size();
  auto example = [&](std::string text) {
    if (c.examples.size() < kMaxComparisonExamples) c.examples.push_back(std::move(text));
  };
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    if (j >= b.size() || (i < a.size() && a[i].t_ns < b[j].t_ns)) {
      ++c.only_in_a;
      example("t_ns " + std::to_string(a[i].t_ns) + ": only in the first");
      ++i;
      continue;
    }
    if (i >= a.size() || b[j].t_ns < a[i].t_ns) {
      ++c.only_in_b;
      example("t_ns " + std::to_string(b[j].t_ns) + ": only in the second");
      ++j;
      continue;
    }
    const PositionRow& x = a[i++];
    const PositionRow& y = b[j++];
    ++c.matched;
    const std::string at = "t_ns " + std::to_string(x.t_ns) + ": ";
    if (x.source != y.source) {
      ++c.source_differs;
      example(at + to_string(x.source) + " against " + to_string(y.source));
      continue;
    }
    if (x.led_ids != y.led_ids) {
      ++c.leds_differ;
      example(at + "LEDs " + ids_text(x.led_ids) + " against " + ids_text(y.led_ids));
    }
    const double d = std::hypot(std::hypot(x.x_m - y.x_m, x.y_m - y.y_m), x.z_m - y.z_m);
    const double dyaw = std::abs(wrap_angle_rad(x.yaw_rad - y.yaw_rad));
    c.max_position_diff_m = std::max(c.max_position_diff_m, d);
    c.max_yaw_diff_rad = std::max(c.max_yaw_diff_rad, dyaw);
    if (d > tolerance.max_position_m || dyaw > tolerance.max_yaw_rad) {
      ++c.pose_differs;
      char text[160];
      std::snprintf(text, sizeof text, "%s%s pose %.1f mm, %.3f deg apart", at.c_str(), to_string(x.source),
                    d * 1e3, dyaw * 180.0 / 3.14159265358979323846);
      example(text);
    }
  }
  return c;
}

std::string format_comparison(const AnswerComparison& c) {
  char head[200];
  std::snprintf(head, sizeof head, "%s: %zu / %zu rows, %zu matched, max %.3f mm / %.4f deg",
                c.same() ? "same" : "DIFFERENT", c.rows_a, c.rows_b, c.matched, c.max_position_diff_m * 1e3,
                c.max_yaw_diff_rad * 180.0 / 3.14159265358979323846);
  std::string out = head;
  if (!c.same()) {
    out += " (only in first " + std::to_string(c.only_in_a) + ", only in second " + std::to_string(c.only_in_b) +
           ", source " + std::to_string(c.source_differs) + ", LEDs " + std::to_string(c.leds_differ) + ", pose " +
           std::to_string(c.pose_differs) + ")";
    for (const std::string& e : c.examples) out += "\n  " + e;
  }
  return out;
}

}  // namespace vlp::evaluation
