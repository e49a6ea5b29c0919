// vlp-eval: simulates the standard scenarios, replays them and prints the
// accuracy tables and the targets with PASS/FAIL. Exit code 0 when
// every target passes, 1 when one fails, 2 on a usage or run error.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "evaluation/score_table.h"
#include "tools/eval/calibration_draws.h"
#include "tools/eval/eval_case.h"
#include "tools/eval/photo_eval.h"

namespace {

// Each draw renders and replays the whole case again.
constexpr int kMaxCalibrationDraws = 100;
// Without rendering a draw costs a few milliseconds.
constexpr int kMaxExplainedDraws = 100000;

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulate, replay and score the standard vlp scenarios against the accuracy targets"};
  bool quick = false;
  std::uint64_t seed = 1;
  std::string workdir = (std::filesystem::temp_directory_path() / "vlp-eval").string();
  std::string sync = "interpolate";
  std::string only;
  int threads = 2;
  int calibration_draws = 1;
  int explained_draws = 0;
  app.add_flag("--quick", quick, "smaller scenarios (a few minutes less, rougher figures)");
  app.add_option("--seed", seed, "simulation seed");
  app.add_option("--workdir", workdir, "where the recordings are written");
  app.add_option("--threads", threads, "simulation and decoding threads")->check(CLI::Range(1, 64));
  app.add_option("--sync", sync, "yaw synchronization policy")
      ->check(CLI::IsMember({"filter", "latest", "interpolate"}));
  app.add_option("--only", only, "run only the case with this name");
  app.add_option("--calibration-draws", calibration_draws,
                 "score cases with calibration errors over this many draws (calibration seeds seed .. seed+N-1, "
                 "same scene and noise); the target is held against the mean over the draws")
      ->check(CLI::Range(1, kMaxCalibrationDraws));
  app.add_option("--explained-draws", explained_draws,
                 "also print the error this many calibration draws alone explain (no rendering; the draws' "
                 "expected mean, which the rendered draws sample)")
      ->check(CLI::Range(0, kMaxExplainedDraws));
  std::string photos;
  app.add_option("--photos", photos,
                 "instead of the simulated cases: the Luxapose photos under DIR (a fetched "
                 "lab11/vlc-localization processing/ folder), as recordings in --workdir, replayed and scored");
  CLI11_PARSE(app, argc, argv);

  if (!photos.empty()) {
    vlp::eval::PhotoEvalOptions photo_options;
    photo_options.photos_dir = photos;
    photo_options.workdir = std::filesystem::path(workdir) / "photos";
    photo_options.replay.sync = vlp::parse_sync_policy(sync).value();
    photo_options.replay.threads = threads;
    auto results = vlp::eval::run_photo_eval(photo_options);
    if (!results) {
      std::fprintf(stderr, "vlp-eval: %s\n", results.error().message.c_str());
      return 2;
    }
    std::printf("== photos (%s; recordings in %s)\n%s\n", photos.c_str(), photo_options.workdir.string().c_str(),
                vlp::eval::format_photo_table(*results).c_str());
    const vlp::eval::PhotoTargets t = vlp::eval::check_photo_targets(*results);
    std::printf("targets (photos)\n  every LED in view identified: %s\n  no wrong ids: %s\n", t.all_identified ? "PASS" : "FAIL",
                t.no_wrong_ids ? "PASS" : "FAIL");
    if (t.position_within_luxapose)
      std::printf("  x_0_y_1.27.jpg position within Luxapose's 3.7 cm: %s\n", *t.position_within_luxapose ? "PASS" : "FAIL");
    const bool pass = t.all_identified && t.no_wrong_ids && t.position_within_luxapose.value_or(false);
    std::printf("%s\n", pass ? "ALL TARGETS PASS" : "SOME TARGETS FAIL");
    return pass ? 0 : 1;
  }

  vlp::eval::EvalRunOptions options;
  options.seed = seed;
  options.workdir = workdir;
  options.threads = threads;
  options.replay.sync = vlp::parse_sync_policy(sync).value();

  std::vector<vlp::eval::EvalCaseResult> results;
  for (const vlp::eval::EvalCase& standard : vlp::eval::standard_cases(quick)) {
    if (!only.empty() && standard.name != only) continue;
    const int draws = standard.calibration_error ? calibration_draws : 1;
    std::vector<vlp::eval::EvalCaseResult> case_draws;
    for (int k = 0; k < draws; ++k) {
      vlp::eval::EvalCase c = standard;
      if (c.calibration_error) c.calibration_seed = seed + static_cast<std::uint64_t>(k);
      std::fprintf(stderr, "vlp-eval: %s%s ...\n", c.name.c_str(),
                   draws > 1 ? (" draw " + std::to_string(k)).c_str() : "");
      auto r = vlp::eval::run_case(c, options);
      if (!r) {
        std::fprintf(stderr, "vlp-eval: %s\n", r.error().message.c_str());
        return 2;
      }
      if (k == 0) {
        std::printf("== %s (%s%s, %zu frames, seed %llu; simulated in %.1f s, replayed in %.1f s)\n",
                    c.name.c_str(), c.scenario.c_str(), c.calibration_error ? ", calibration errors" : "",
                    r->frames, static_cast<unsigned long long>(seed), r->simulate_s, r->replay_stats.elapsed_s);
        for (const auto& [reason, count] : r->replay_stats.no_fix_reasons)
          std::printf("   frames without a VLP fix, %s: %zu\n", reason.c_str(), count);
        std::printf("%s\n", vlp::evaluation::format_recording_score(r->score).c_str());
      }
      std::fflush(stdout);  // long runs: show each case as it completes
      case_draws.push_back(std::move(r).value());
    }
    if (standard.calibration_error) {
      std::printf("%s: calibration draws (error sizes rendered against written; explained = the draw alone, "
                  "exact projections, true yaw)\n%s\n",
                  standard.name.c_str(),
                  vlp::eval::format_draws(case_draws, vlp::eval::kGridCalibMeanTargetCm,
                                           vlp::eval::kGridCalibWorstDrawTargetCm)
                      .c_str());
      if (explained_draws > 0) {
        auto e = vlp::eval::explain_case_draws(standard, options, explained_draws);
        if (!e) {
          std::fprintf(stderr, "vlp-eval: %s\n", e.error().message.c_str());
          return 2;
        }
        std::printf("%s: explained by %zu calibration draws alone (seeds %llu..%llu, no rendering): mean of the "
                    "draws' means %.3f cm (median %.3f, p90 %.3f, max %.3f)\n\n",
                    standard.name.c_str(), e->count, static_cast<unsigned long long>(seed),
                    static_cast<unsigned long long>(seed) + static_cast<unsigned long long>(explained_draws) - 1,
                    e->mean, e->median, e->p90, e->max);
      }
      std::fflush(stdout);
    }
    results.insert(results.end(), case_draws.begin(), case_draws.end());
  }
  const auto checks = vlp::eval::check_targets(results);
  std::printf("targets (sync %s)\n%s", sync.c_str(), vlp::eval::format_targets(checks).c_str());
  bool all_pass = true;
  for (const auto& c : checks) all_pass = all_pass && c.pass;
  std::printf("%s\n", all_pass ? "ALL TARGETS PASS" : "SOME TARGETS FAIL");
  return all_pass ? 0 : 1;
}
