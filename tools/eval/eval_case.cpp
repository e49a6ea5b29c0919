#include "tools/eval/eval_case.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tools/eval/calibration_draws.h"

namespace vlp::eval {

namespace {

Expected<sim::ScenarioSpec> case_scenario(const EvalCase& spec, const EvalRunOptions& options) {
  sim::ScenarioOptions scenario_options;
  scenario_options.seed = options.seed;
  scenario_options.size = spec.size;
  scenario_options.width_px = spec.width_px;
  scenario_options.height_px = spec.height_px;
  auto scenario = sim::make_scenario(spec.scenario, scenario_options);
  if (!scenario) return make_error(scenario.error().code, spec.name + ": " + scenario.error().message);
  return scenario;
}

// The solver settings of the replay, and the scenario's yaw noise.
ExplainedErrorOptions explained_options(const sim::ScenarioSpec& scenario, const EvalRunOptions& options) {
  ExplainedErrorOptions explained;
  explained.floor = options.replay.use_floor
                        ? std::optional<FlatFloor>(FlatFloor{options.replay.floor_z_m, options.replay.floor_sigma_m})
                        : std::nullopt;
  explained.yaw_sigma_rad = std::max(scenario.sensors.yaw_noise_sigma_rad, explained.yaw_sigma_rad);
  return explained;
}

}  // namespace

Expected<evaluation::ErrorStats> explain_case_draws(const EvalCase& spec, const EvalRunOptions& options, int draws) {
  auto scenario = case_scenario(spec, options);
  if (!scenario) return scenario.error();
  return explained_over_draws_cm(*scenario, sim::SimulationOptions{}.calibration_error_params, options.seed, draws,
                                 explained_options(*scenario, options));
}

Expected<EvalCaseResult> run_case(const EvalCase& spec, const EvalRunOptions& options) {
  auto scenario = case_scenario(spec, options);
  if (!scenario) return scenario.error();
  sim::SimulationOptions sim_options;
  sim_options.seed = options.seed;
  sim_options.calibration_error = spec.calibration_error;
  sim_options.calibration_seed = spec.calibration_seed;
  auto simulation = sim::Simulation::create(*scenario, sim_options);
  if (!simulation) return make_error(simulation.error().code, spec.name + ": " + simulation.error().message);

  EvalCaseResult result;
  result.spec = spec;
  result.recording_dir = options.workdir / spec.name;
  sim::OutputOptions out;
  out.crops = spec.crops;
  out.threads = options.threads;
  out.overwrite = true;
  const auto started = std::chrono::steady_clock::now();
  auto written = sim::write_recording(*simulation, result.recording_dir, out);
  if (!written) return make_error(written.error().code, spec.name + ": " + written.error().message);
  result.simulate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  result.frames = written->frames;
  if (spec.calibration_error) {
    result.calibration_draw = describe_draw(simulation->written(), simulation->rendered());
    result.explained_error_cm = explained_error_cm(simulation->spec(), simulation->written(), simulation->rendered(),
                                                   explained_options(*scenario, options));
  }

  auto recording = read_recording(result.recording_dir);
  if (!recording) return make_error(recording.error().code, spec.name + ": " + recording.error().message);
  replay::ReplayOptions replay_options = options.replay;
  replay_options.threads = options.threads;
  auto replayed = replay::replay_recording(*recording, replay_options);
  if (!replayed) return make_error(replayed.error().code, spec.name + ": " + replayed.error().message);
  result.replay_stats = replayed->stats;
  result.score = evaluation::score_recording(*recording, replayed->positions, replayed->detections);
  return result;
}

std::vector<EvalCase> standard_cases(bool quick) {
  auto sized = [quick](int quick_size) { return quick ? std::optional<int>(quick_size) : std::nullopt; };
  return {
      EvalCase{"grid", "grid", false, false, sized(13), {}, {}, {}},
      EvalCase{"grid-calib", "grid", true, false, sized(13), {}, {}, {}},
      EvalCase{"moving", "moving", false, false, sized(150), {}, {}, {}},
      EvalCase{"interference", "interference", false, false, sized(60), {}, {}, {}},
      EvalCase{"fast-id", "fast-id", false, false, sized(60), {}, {}, {}},
      EvalCase{"moving-lowfreq", "moving-lowfreq", false, false, sized(300), {}, {}, {}},
      EvalCase{"grid-harsh", "grid-harsh", false, false, sized(13), {}, {}, {}},
      // The two kinds of real LED of the Luxapose photos (sim/led_models.h),
      // small: 10 grid stops each, diffused bulbs and bare LEDs in halos.
      EvalCase{"bulb", "bulb", false, false, 50, {}, {}, {}},
      EvalCase{"bloom", "bloom", false, false, 50, {}, {}, {}},
  };
}

namespace {

// Stands for a figure that could not be measured; fails every at_most check.
constexpr double kNoValue = 1e9;

TargetCheck at_most(const std::string& name, const std::string& what, double value, double limit,
                    const std::string& unit) {
  return TargetCheck{name, what, value, "<=", limit, unit, value <= limit};
}
TargetCheck at_least(const std::string& name, const std::string& what, double value, double limit,
                     const std::string& unit) {
  return TargetCheck{name, what, value, ">=", limit, unit, value >= limit};
}

}  // namespace

std::vector<TargetCheck> check_targets(const std::vector<EvalCaseResult>& results) {
  // Results sharing a case name are draws of one case (calibration draws):
  // they are checked together, in the order the cases first appear.
  std::vector<std::vector<EvalCaseResult>> groups;
  for (const EvalCaseResult& r : results) {
    auto same = [&](const std::vector<EvalCaseResult>& g) { return g.front().spec.name == r.spec.name; };
    auto it = std::find_if(groups.begin(), groups.end(), same);
    if (it == groups.end()) groups.push_back({r});
    else it->push_back(r);
  }
  std::vector<TargetCheck> checks;
  for (const std::vector<EvalCaseResult>& group : groups) {
    const EvalCaseResult& r = group.front();
    const std::string n = group.size() > 1 ? r.spec.name + " x" + std::to_string(group.size()) : r.spec.name;
    if (r.score.positions) {
      const evaluation::PositionScore& p = *r.score.positions;
      const evaluation::SourceScore* vlp = p.find("vlp");
      const evaluation::SourceScore* all = p.find("all");
      const evaluation::ErrorStats none;
      const evaluation::ErrorStats& v = vlp ? vlp->horizontal_error_cm : none;
      if (r.spec.name == "bulb" || r.spec.name == "bloom") {
        // The grid's stops under real LED kinds: every frame fixed, as
        // accurately as the grid (a halo gives no depth; the floor does).
        checks.push_back(at_most(n, "vlp mean horizontal error", v.mean, 0.5, "cm"));
        checks.push_back(at_most(n, "vlp p90 horizontal error", v.p90, 1.0, "cm"));
        checks.push_back(at_most(n, "vlp max horizontal error", v.max, 2.0, "cm"));
        checks.push_back(at_least(n, "vlp coverage", vlp ? 100.0 * vlp->coverage : 0.0, 100.0, "%"));
      } else if (r.spec.name == "grid") {
        checks.push_back(at_most(n, "vlp mean horizontal error", v.mean, 0.5, "cm"));
        checks.push_back(at_most(n, "vlp p90 horizontal error", v.p90, 1.0, "cm"));
        checks.push_back(at_most(n, "vlp max horizontal error", v.max, 2.0, "cm"));
        checks.push_back(at_least(n, "vlp coverage", vlp ? 100.0 * vlp->coverage : 0.0, 100.0, "%"));
      } else if (r.spec.name == "grid-calib") {
        const DrawsSummary d = summarize_draws(group);
        // A draw without any fix has no mean: fail rather than average it away.
        const double mean = d.draw_means_cm.count == d.draws ? d.draw_means_cm.mean : kNoValue;
        checks.push_back(at_most(n, group.size() > 1 ? "vlp mean horizontal error over draws"
                                                     : "vlp mean horizontal error",
                                 mean, kGridCalibMeanTargetCm, "cm"));
        const double worst = d.draw_means_cm.count == d.draws ? d.draw_means_cm.max : kNoValue;
        checks.push_back(at_most(n, group.size() > 1 ? "vlp mean horizontal error of the worst draw"
                                                     : "vlp mean horizontal error (one draw)",
                                 worst, kGridCalibWorstDrawTargetCm, "cm"));
      } else if (r.spec.name == "moving") {
        checks.push_back(at_least(n, "coverage from the first fix (vlp + odom)",
                                  all ? 100.0 * all->coverage_after_first_fix : 0.0, 100.0, "%"));
        checks.push_back(at_most(n, "vlp mean horizontal error", v.mean, 1.0, "cm"));
        checks.push_back(at_most(n, "all rows mean horizontal error", all ? all->horizontal_error_cm.mean : 0.0,
                                 2.0, "cm"));
      } else if (r.spec.name == "moving-lowfreq") {
        checks.push_back(at_most(n, "vlp mean horizontal error", v.mean, kMovingLowfreqMeanTargetCm, "cm"));
      } else if (r.spec.name == "grid-harsh") {
        checks.push_back(at_most(n, "vlp mean horizontal error", v.mean, kGridHarshMeanTargetCm, "cm"));
      }
    }
    if (r.score.detections) {
      // Counts summed over the draws; frequency errors: the worst draw.
      std::size_t wrong = 0, non_leds = 0, in_view = 0, identified = 0, outside = 0;
      double median_hz = 0.0, p90_hz = 0.0;
      for (const EvalCaseResult& g : group) {
        if (!g.score.detections) continue;
        const evaluation::DetectionScore& d = *g.score.detections;
        wrong += d.wrong_ids;
        non_leds += d.ids_on_non_leds;
        in_view += d.fully_in_view;
        identified += d.fully_in_view_identified;
        outside += d.outside_image;
        median_hz = std::max(median_hz, d.abs_frequency_error_hz.median);
        p90_hz = std::max(p90_hz, d.abs_frequency_error_hz.p90);
      }
      checks.push_back(at_most(n, "wrong ids", static_cast<double>(wrong), 0.0, ""));
      checks.push_back(at_most(n, "ids on lights that are no LED", static_cast<double>(non_leds), 0.0, ""));
      checks.push_back(at_most(n, "detections outside the image", static_cast<double>(outside), 0.0, ""));
      // Issue 12 asks 99.5 % of the moving low-frequency drive; every other
      // case has identified every LED fully in view and keeps doing so.
      const double identified_target = r.spec.name == "moving-lowfreq" ? kMovingLowfreqIdentifiedTargetPercent : 100.0;
      if (in_view > 0) {
        checks.push_back(at_least(n, "LEDs fully in view identified",
                                  100.0 * static_cast<double>(identified) / static_cast<double>(in_view),
                                  identified_target, "%"));
      }
      if (r.spec.name == "moving-lowfreq") {
        // "The lowest frequencies included": each LED by itself.
        for (const evaluation::LedFrequencyScore& l : r.score.detections->per_led) {
          if (l.fully_in_view == 0) continue;
          char what[96];
          std::snprintf(what, sizeof(what), "LED %u (%.0f Hz) fully in view identified", l.led_id, l.frequency_hz);
          checks.push_back(at_least(n, what,
                                    100.0 * static_cast<double>(l.fully_in_view_identified) /
                                        static_cast<double>(l.fully_in_view),
                                    kMovingLowfreqIdentifiedTargetPercent, "%"));
        }
      }
      if (r.spec.name == "grid-harsh") {
        const evaluation::ErrorStats& depth = r.score.detections->abs_depth_error_cm;
        checks.push_back(at_most(n, "mean depth error (from the diameter)", depth.count > 0 ? depth.mean : kNoValue,
                                 kGridHarshDepthTargetCm, "cm"));
      }
      checks.push_back(at_most(n, "frequency error median", median_hz, 5.0, "Hz"));
      checks.push_back(at_most(n, "frequency error p90", p90_hz, 10.0, "Hz"));
      for (const evaluation::LedFrequencyScore& l : r.score.detections->per_led) {
        if (r.spec.name != "fast-id" || std::abs(l.frequency_hz - 4919.8) > 1.0) continue;
        checks.push_back(at_most(n, "4919.8 Hz LED frequency error median", l.abs_error_hz.median, 5.0, "Hz"));
        checks.push_back(at_most(n, "4919.8 Hz LED frequency error p90", l.abs_error_hz.p90, 10.0, "Hz"));
      }
    }
  }
  return checks;
}

std::string format_targets(const std::vector<TargetCheck>& checks) {
  std::string out = "case            target                                          value        limit  result\n";
  char line[256];
  for (const TargetCheck& c : checks) {
    std::snprintf(line, sizeof(line), "%-15s %-44s %10.3f %s %7.3f %-3s %s\n", c.case_name.c_str(), c.what.c_str(),
                  c.value, c.comparison.c_str(), c.limit, c.unit.c_str(), c.pass ? "PASS" : "FAIL");
    out += line;
  }
  return out;
}

}  // namespace vlp::eval
