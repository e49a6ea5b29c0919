#pragma once
// One evaluation case: simulate a standard scenario into a recording, replay
// it, score it. vlp-eval runs the standard set; the end-to-end tests run
// tiny ones.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/expected.h"
#include "core/yaw_synchronizer.h"
#include "evaluation/recording_score.h"
#include "tools/eval/calibration_draw.h"
#include "tools/replay/replay.h"

namespace vlp::eval {

struct EvalCase {
  std::string name;      // e.g. "grid-calib"
  std::string scenario;  // a sim::scenario_names() entry
  bool calibration_error = false;
  bool crops = false;          // store crops (robot-style) instead of full frames
  std::optional<int> size;     // frames (grid: 5 per stop); nullopt: the scenario's default
  std::optional<int> width_px;   // smaller sensors for tests
  std::optional<int> height_px;
  // Seed of the calibration errors alone; unset: the run's seed. Several
  // draws of one case differ only here (same scene, same noise).
  std::optional<std::uint64_t> calibration_seed;
};

struct EvalRunOptions {
  std::uint64_t seed = 1;
  std::filesystem::path workdir;  // each case writes workdir/<name>/
  int threads = 1;
  replay::ReplayOptions replay;
};

struct EvalCaseResult {
  EvalCase spec;
  evaluation::RecordingScore score;
  replay::ReplayStats replay_stats;
  std::size_t frames = 0;
  double simulate_s = 0.0;
  std::filesystem::path recording_dir;
  // With calibration errors: the draw's sizes and the error it alone explains.
  std::optional<CalibrationDrawSize> calibration_draw;
  std::optional<evaluation::ErrorStats> explained_error_cm;
};

Expected<EvalCaseResult> run_case(const EvalCase& spec, const EvalRunOptions& options);

// For a case with calibration errors: the explained mean error of `draws`
// calibration draws from the run's seed on (calibration_draw.h), no rendering.
Expected<evaluation::ErrorStats> explain_case_draws(const EvalCase& spec, const EvalRunOptions& options, int draws);

// The standard set: grid (exact), grid with calibration errors, moving,
// interference, fast-id, moving-lowfreq and grid-harsh; --quick makes each a
// fraction of the size; then bulb and bloom (the grid's stops under real LED
// kinds, 50 frames).
std::vector<EvalCase> standard_cases(bool quick);

// A target of the issue, checked against one case's figures.
struct TargetCheck {
  std::string case_name;
  std::string what;    // e.g. "vlp mean horizontal error"
  double value = 0.0;
  std::string comparison;  // "<=" or ">="
  double limit = 0.0;
  std::string unit;
  bool pass = false;
};

// The target for grid with calibration errors: mean horizontal error.
// Issue 12: mean over the draws at most 2.0 cm, and no draw's mean over 3.0 cm.
inline constexpr double kGridCalibMeanTargetCm = 2.0;
inline constexpr double kGridCalibWorstDrawTargetCm = 3.0;
// Issue 12: moving at 0.5 m/s, 1.5-5 kHz (moving-lowfreq): every LED fully
// in view identified in at least 99.5 % of frames, fixes mean at most 0.7 cm.
inline constexpr double kMovingLowfreqIdentifiedTargetPercent = 99.5;
inline constexpr double kMovingLowfreqMeanTargetCm = 0.7;
// Issue 12: harsh imaging (grid-harsh): mean at most 1.0 cm horizontally and
// at most 1 cm in depth (evaluation::DetectionScore::abs_depth_error_cm).
inline constexpr double kGridHarshMeanTargetCm = 1.0;
inline constexpr double kGridHarshDepthTargetCm = 1.0;

// Results with one case name (draws of one case) are checked together:
// grid-calib by the mean over its draws, detection counts summed.
std::vector<TargetCheck> check_targets(const std::vector<EvalCaseResult>& results);
std::string format_targets(const std::vector<TargetCheck>& checks);

}  // namespace vlp::eval
