#include "tools/eval/calibration_draws.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace vlp::eval {
namespace {

const evaluation::SourceScore* vlp_score(const EvalCaseResult& r) {
  return r.score.positions ? r.score.positions->find("vlp") : nullptr;
}

}  // namespace

DrawsSummary summarize_draws(std::span<const EvalCaseResult> draws) {
  DrawsSummary s;
  s.draws = draws.size();
  std::vector<double> means;
  double explained_sum = 0.0;
  std::size_t explained_n = 0;
  for (const EvalCaseResult& r : draws) {
    if (r.explained_error_cm && r.explained_error_cm->count > 0) {
      explained_sum += r.explained_error_cm->mean;
      ++explained_n;
    }
    const evaluation::SourceScore* vlp = vlp_score(r);
    if (!vlp || vlp->horizontal_error_cm.count == 0) continue;
    means.push_back(vlp->horizontal_error_cm.mean);
  }
  s.draw_means_cm = evaluation::summarize(means);
  s.min_draw_mean_cm = means.empty() ? 0.0 : *std::min_element(means.begin(), means.end());
  if (means.size() >= 2) {
    double ss = 0.0;
    for (double m : means) ss += (m - s.draw_means_cm.mean) * (m - s.draw_means_cm.mean);
    s.draw_means_sd_cm = std::sqrt(ss / static_cast<double>(means.size() - 1));
  }
  s.explained_mean_cm = explained_n > 0 ? explained_sum / static_cast<double>(explained_n) : 0.0;
  return s;
}

std::string format_draws(std::span<const EvalCaseResult> draws, double target_mean_cm, double target_draw_cm) {
  std::string out =
      "draw  cal_seed  tilt_deg (x, y)        yaw_deg  mount_mm  led_mm  focal_%  pp_px |  fixes  mean_cm  p90_cm  "
      "max_cm | explained_mean_cm  max_cm | draw mean <= " + std::to_string(target_draw_cm).substr(0, 4) + "\n";
  char line[512];
  for (std::size_t k = 0; k < draws.size(); ++k) {
    const EvalCaseResult& r = draws[k];
    const CalibrationDrawSize size = r.calibration_draw.value_or(CalibrationDrawSize{});
    const evaluation::SourceScore* vlp = vlp_score(r);
    const evaluation::ErrorStats none;
    const evaluation::ErrorStats& e = vlp ? vlp->horizontal_error_cm : none;
    const evaluation::ErrorStats x = r.explained_error_cm.value_or(none);
    std::snprintf(line, sizeof(line),
                  "%4zu %9llu  %5.2f (%+5.2f, %+5.2f)  %+7.2f  %8.1f  %6.1f  %+7.3f  %5.2f | %6zu  %7.3f  %6.3f  "
                  "%6.3f | %17.3f  %6.3f | %s\n",
                  k, static_cast<unsigned long long>(r.spec.calibration_seed.value_or(0)), size.mount_tilt_deg,
                  size.mount_tilt_x_deg, size.mount_tilt_y_deg, size.mount_yaw_deg, size.mount_shift_mm,
                  size.led_shift_mm, size.focal_length_percent, size.principal_point_px, e.count, e.mean, e.p90,
                  e.max, x.mean, x.max, e.count > 0 && e.mean <= target_draw_cm ? "PASS" : "MISS");
    out += line;
  }
  const DrawsSummary s = summarize_draws(draws);
  std::snprintf(line, sizeof(line),
                "over %zu draws: mean of the draws' means %.3f cm (sd %.3f, min %.3f, median %.3f, p90 %.3f, max "
                "%.3f); explained by the draws alone %.3f cm; target mean <= %.3f cm: %s; worst draw <= %.3f cm: %s\n",
                s.draws, s.draw_means_cm.mean, s.draw_means_sd_cm, s.min_draw_mean_cm, s.draw_means_cm.median,
                s.draw_means_cm.p90, s.draw_means_cm.max, s.explained_mean_cm, target_mean_cm,
                s.draw_means_cm.count == s.draws && s.draw_means_cm.mean <= target_mean_cm ? "PASS" : "MISS",
                target_draw_cm,
                s.draw_means_cm.count == s.draws && s.draw_means_cm.max <= target_draw_cm ? "PASS" : "MISS");
  out += line;
  return out;
}

}  // namespace vlp::eval
