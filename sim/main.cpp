// vlp-sim: renders a standard scenario and writes it as a recording.
//   vlp-sim --scenario grid --out DIR [--seed N] [--frames N] [--calibration-error [--calibration-seed N]]
//           [--crops] [--width W --height H] [--yaw-noise-deg X] [--threads N]
// Exit codes: 0 written, 2 bad arguments, 1 the simulation or writing failed.

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "codec/png_codec.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

std::string joined_names() {
  std::string s;
  for (const auto& n : vlp::sim::scenario_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vlp-sim: rolling-shutter VLP simulator writing recordings"};
  std::string scenario_name;
  std::string out_dir;
  std::uint64_t seed = 1;
  std::optional<std::uint64_t> calibration_seed;
  int frames = 0;
  int width = 0, height = 0;
  double yaw_noise_deg = -1.0;
  bool calibration_error = false, crops = false, overwrite = false, list = false, quiet = false;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int png_level = vlp::kDefaultPngCompressionLevel;
  int crop_margin = 8;

  app.add_option("--scenario", scenario_name, "scenario: " + joined_names());
  app.add_option("--out", out_dir, "recording folder to create");
  app.add_option("--seed", seed, "random seed (same seed, same bytes)");
  app.add_option("--frames", frames, "number of frames (grid: 5 per stop, at most 325)")->check(CLI::PositiveNumber);
  app.add_flag("--calibration-error", calibration_error,
               "render with camera, mount and LED positions perturbed from the ones written");
  app.add_option("--calibration-seed", calibration_seed,
                 "seed of the calibration errors only (default: --seed), for several draws on one scene");
  app.add_flag("--crops", crops, "store crops around every light instead of full frames");
  app.add_option("--crop-margin", crop_margin, "pixels added around each light's box in --crops mode")
      ->check(CLI::Range(0, vlp::sim::kMaxCropMarginPx));
  app.add_option("--width", width, "sensor width in px (focal length scales to keep the field of view)")
      ->check(CLI::PositiveNumber);
  app.add_option("--height", height, "sensor height in px")->check(CLI::PositiveNumber);
  app.add_option("--yaw-noise-deg", yaw_noise_deg, "1-sigma white noise of yaw.csv in degrees")
      ->check(CLI::Range(0.0, 45.0));
  app.add_option("--threads", threads, "render threads")->check(CLI::Range(1, vlp::sim::kMaxWriterThreads));
  app.add_option("--png-level", png_level, "zlib level 0..9")
      ->check(CLI::Range(vlp::kMinPngCompressionLevel, vlp::kMaxPngCompressionLevel));
  app.add_flag("--overwrite", overwrite, "replace an existing recording in --out");
  app.add_flag("--list", list, "list the scenarios and exit");
  app.add_flag("--quiet", quiet, "no progress output");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (list) {
    for (const auto& name : vlp::sim::scenario_names()) {
      auto spec = vlp::sim::make_scenario(name, vlp::sim::ScenarioOptions{});
      std::printf("%-13s %s\n", name.c_str(), spec.ok() ? spec->description.c_str() : spec.error().message.c_str());
    }
    return kExitOk;
  }
  if (scenario_name.empty() || out_dir.empty()) {
    std::fprintf(stderr, "vlp-sim: --scenario and --out are required (scenarios: %s)\n", joined_names().c_str());
    return kExitUsage;
  }
  if ((width > 0) != (height > 0)) {
    std::fprintf(stderr, "vlp-sim: --width and --height go together (got width %d, height %d)\n", width, height);
    return kExitUsage;
  }

  vlp::sim::ScenarioOptions scenario_options;
  scenario_options.seed = seed;
  if (frames > 0) scenario_options.size = frames;
  if (width > 0) {
    scenario_options.width_px = width;
    scenario_options.height_px = height;
  }
  if (yaw_noise_deg >= 0.0) scenario_options.yaw_noise_deg = yaw_noise_deg;
  auto spec = vlp::sim::make_scenario(scenario_name, scenario_options);
  if (!spec.ok()) {
    std::fprintf(stderr, "vlp-sim: %s\n", spec.error().message.c_str());
    return spec.error().code == vlp::ErrorCode::kInternal ? kExitFailed : kExitUsage;
  }

  const auto started = std::chrono::steady_clock::now();
  vlp::sim::SimulationOptions sim_options;
  sim_options.seed = seed;
  sim_options.calibration_error = calibration_error;
  sim_options.calibration_seed = calibration_seed;
  auto sim = vlp::sim::Simulation::create(*spec, sim_options);
  if (!sim.ok()) {
    std::fprintf(stderr, "vlp-sim: %s\n", sim.error().message.c_str());
    return kExitFailed;
  }
  if (!quiet) {
    std::printf("vlp-sim: scenario %s, %zu frames of %dx%d, %zu LEDs, %zu other lights, seed %llu%s%s\n",
                spec->name.c_str(), sim->frame_count(), spec->camera.width_px, spec->camera.height_px,
                spec->map.leds.size(), spec->interference.size(), static_cast<unsigned long long>(seed),
                calibration_error ? ", calibration errors" : "", crops ? ", crops" : "");
  }

  vlp::sim::OutputOptions out_options;
  out_options.crops = crops;
  out_options.crop_margin_px = crop_margin;
  out_options.threads = threads;
  out_options.png_compression_level = png_level;
  out_options.overwrite = overwrite;
  std::size_t last_percent = 101;
  if (!quiet) {
    out_options.progress = [&](std::size_t done, std::size_t total) {
      const std::size_t percent = total ? done * 100 / total : 100;
      if (percent == last_percent) return;
      last_percent = percent;
      std::fprintf(stderr, "\r  frames %zu/%zu (%zu%%)", done, total, percent);
      if (done == total) std::fprintf(stderr, "\n");
    };
  }
  auto summary = vlp::sim::write_recording(*sim, out_dir, out_options);
  if (!summary.ok()) {
    std::fprintf(stderr, "\nvlp-sim: %s\n", summary.error().message.c_str());
    return kExitFailed;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (!quiet) {
    std::printf("vlp-sim: wrote %s: %zu frames, %zu images, %zu LEDs, %zu other lights, yaw %zu, odom %zu, truth %zu%s "
                "rows in %.1f s (%.1f frames/s, %d threads)\n",
                out_dir.c_str(), summary->frames, summary->images, summary->leds, summary->other_lights,
                summary->yaw_rows, summary->odom_rows, summary->truth_rows,
                summary->slam_rows ? (", slam " + std::to_string(summary->slam_rows)).c_str() : "", seconds,
                seconds > 0 ? static_cast<double>(summary->frames) / seconds : 0.0, threads);
  }
  return kExitOk;
}
