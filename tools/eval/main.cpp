// vlp-eval: simulates the standard scenarios, replays them and prints the
// accuracy tables and the targets with PASS/FAIL. Exit code 0 when
// every target passes, 1 when one fails, 2 on a usage or run error.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "evaluation/score_table.h"
#include "tools/eval/eval_case.h"

int main(int argc, char** argv) {
  CLI::App app{"Simulate, replay and score the standard vlp scenarios against the accuracy targets"};
  bool quick = false;
  std::uint64_t seed = 1;
  std::string workdir = (std::filesystem::temp_directory_path() / "vlp-eval").string();
  std::string sync = "interpolate";
  std::string only;
  int threads = 2;
  app.add_flag("--quick", quick, "smaller scenarios (a few minutes less, rougher figures)");
  app.add_option("--seed", seed, "simulation seed");
  app.add_option("--workdir", workdir, "where the recordings are written");
  app.add_option("--threads", threads, "simulation and decoding threads")->check(CLI::Range(1, 64));
  app.add_option("--sync", sync, "yaw synchronization policy")
      ->check(CLI::IsMember({"filter", "latest", "interpolate"}));
  app.add_option("--only", only, "run only the case with this name");
  CLI11_PARSE(app, argc, argv);

  vlp::eval::EvalRunOptions options;
  options.seed = seed;
  options.workdir = workdir;
  options.threads = threads;
  options.replay.sync = vlp::parse_sync_policy(sync).value();

  std::vector<vlp::eval::EvalCaseResult> results;
  for (const vlp::eval::EvalCase& c : vlp::eval::standard_cases(quick)) {
    if (!only.empty() && c.name != only) continue;
    std::fprintf(stderr, "vlp-eval: %s ...\n", c.name.c_str());
    auto r = vlp::eval::run_case(c, options);
    if (!r) {
      std::fprintf(stderr, "vlp-eval: %s\n", r.error().message.c_str());
      return 2;
    }
    std::printf("== %s (%s%s, %zu frames, seed %llu; simulated in %.1f s, replayed in %.1f s)\n", c.name.c_str(),
                c.scenario.c_str(), c.calibration_error ? ", calibration errors" : "", r->frames,
                static_cast<unsigned long long>(seed), r->simulate_s, r->replay_stats.elapsed_s);
    for (const auto& [reason, count] : r->replay_stats.no_fix_reasons)
      std::printf("   frames without a VLP fix, %s: %zu\n", reason.c_str(), count);
    std::printf("%s\n", vlp::evaluation::format_recording_score(r->score).c_str());
    std::fflush(stdout);  // long runs: show each case as it completes
    results.push_back(std::move(r).value());
  }
  const auto checks = vlp::eval::check_targets(results);
  std::printf("targets (sync %s)\n%s", sync.c_str(), vlp::eval::format_targets(checks).c_str());
  bool all_pass = true;
  for (const auto& c : checks) all_pass = all_pass && c.pass;
  std::printf("%s\n", all_pass ? "ALL TARGETS PASS" : "SOME TARGETS FAIL");
  return all_pass ? 0 : 1;
}
