#pragma once
// A case scored over several calibration draws. The target for calibration
// errors speaks of realistic errors of 1 sigma, a distribution: one draw is
// one sample of it (a 2.7 sigma tilt alone moves every fix by 3.6 cm), so
// the figure to hold against the target is the mean over independent draws,
// with the spread between them beside it.

#include <span>
#include <string>

#include "tools/eval/eval_case.h"

namespace vlp::eval {

struct DrawsSummary {
  std::size_t draws = 0;
  // Statistics of the per-draw vlp mean horizontal errors (count = draws).
  evaluation::ErrorStats draw_means_cm;
  double draw_means_sd_cm = 0.0;  // sample standard deviation between draws
  double min_draw_mean_cm = 0.0;
  // Mean over draws of what each draw alone explains (calibration_draw.h).
  double explained_mean_cm = 0.0;
};

// `draws`: results of one case with calibration errors, one per draw. A draw
// without any vlp fix has no mean and is left out of draw_means_cm, whose
// count then falls short of `draws` (format_draws calls that a MISS).
DrawsSummary summarize_draws(std::span<const EvalCaseResult> draws);

// One line per draw (seed, error sizes, measured and explained error, PASS
// or MISS against target_mean_cm) and the summary.
std::string format_draws(std::span<const EvalCaseResult> draws, double target_mean_cm, double target_draw_cm);

}  // namespace vlp::eval
