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
#include "tools/replay/replay.h"

namespace vlp::eval {

struct EvalCase {
  std::string name;      // e.g. "grid-calib"
  std::string scenario;  // a sim::scenario_names() entry
  bool calibration_error = false;
  bool crops = false;          // store crops (robot-style) instead of full frames
  std::optional<int> size;     // frames, or stops for grid; nullopt: the scenario's default
  std::optional<int> width_px;   // smaller sensors for tests
  std::optional<int> height_px;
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
};

Expected<EvalCaseResult> run_case(const EvalCase& spec, const EvalRunOptions& options);

// The standard set: grid (exact), grid with calibration errors, moving,
// interference and fast-id; --quick makes each a fraction of the size.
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

std::vector<TargetCheck> check_targets(const std::vector<EvalCaseResult>& results);
std::string format_targets(const std::vector<TargetCheck>& checks);

}  // namespace vlp::eval
