// vlp-admin calibrate SURVEY -o map.json: the building's LED map from a
// survey recording (frames + slam.csv, no map), with a report, optionally a
// comparison with a reference map and a picture to check before uploading
// (docs/calibration.md). Runs locally; no server. Decoding uses a small
// pool of threads inside vlp_calibration; everything else is this thread.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "admin/text_table.h"
#include "calibration/map_comparison.h"
#include "calibration/recording_survey.h"
#include "calibration/survey_map_file.h"
#include "calibration/survey_picture.h"
#include "calibration/survey_report.h"
#include "recording/map_file.h"
#include "recording/recording_reader.h"

namespace vlp::admin {
namespace {

// Progress lines on stderr: one per this many percent of the frames.
constexpr std::size_t kProgressStepPercent = 10;

struct CalibrateOptions {
  std::string survey;
  std::string output;
  std::string building;
  std::size_t led_count = 0;  // 0: found from the data
  double ceiling_height_m = 0.0;
  double led_diameter_m = 0.0;
  std::string picture;
  std::string compare;
  int threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 2u));
  bool quiet = false;
  CLI::Option* height_option = nullptr;
  CLI::Option* diameter_option = nullptr;
};

int fail(CommandContext& ctx, const Error& e) {
  ctx.err << "vlp-admin: calibrate: " << e.message << "\n";
  return e.code == ErrorCode::kInternal ? kExitInternal : kExitBadFile;
}

int calibrate(CommandContext& ctx, const CalibrateOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  if (o.height_option->count() == o.diameter_option->count()) {
    ctx.err << "vlp-admin: calibrate: give exactly one of --ceiling-height-m and --led-diameter-m\n";
    return kExitUsage;
  }
  calibration::SurveyOptions survey;
  if (o.height_option->count()) survey.ceiling_height_m = o.ceiling_height_m;
  if (o.diameter_option->count()) survey.led_diameter_m = o.led_diameter_m;
  if (o.led_count > 0) survey.led_count = o.led_count;
  std::optional<LedMap> reference;
  if (!o.compare.empty()) {
    // Read first: a typo in the reference path should not cost a decode.
    auto ref = read_map_file(o.compare, MapValidationOptions{0.0, 0.0});
    if (!ref) return fail(ctx, ref.error());
    reference = std::move(*ref);
  }

  RecordingReadOptions read_options;
  read_options.require_map = false;
  read_options.require_yaw = false;
  auto recording = read_recording(o.survey, read_options);
  if (!recording) return fail(ctx, recording.error());
  // The building comes from --building or the recording, so the options are
  // complete (and checked) only now.
  survey.building = o.building.empty() ? recording->meta.building : o.building;
  if (Status s = calibration::validate(survey); !s) {
    ctx.err << "vlp-admin: calibrate: " << s.error().message << "\n";
    return kExitUsage;
  }
  if (recording->map) {
    ctx.err << "vlp-admin: calibrate: note: " << o.survey << " has a map.json; it is not used\n";
  }

  calibration::RecordingSurveyOptions decode;
  decode.threads = o.threads;
  std::size_t next_percent = kProgressStepPercent;
  if (!o.quiet) {
    ctx.err << "vlp-admin: calibrate: decoding " << recording->frames.size() << " images of " << o.survey << " on "
            << o.threads << " thread(s)\n";
    decode.progress = [&](std::size_t done, std::size_t total) {
      const std::size_t percent = total ? done * 100 / total : 100;
      if (percent < next_percent && done != total) return;
      while (next_percent <= percent) next_percent += kProgressStepPercent;
      ctx.err << "vlp-admin: calibrate: " << percent << "% (" << done << "/" << total << " frames)\n";
    };
  }
  calibration::RecordingDecodeStats stats;
  auto accumulator = calibration::survey_from_recording(*recording, decode, &stats);
  if (!accumulator) return fail(ctx, accumulator.error());

  auto result = accumulator->finish(survey);
  if (!result) return fail(ctx, result.error());
  if (Status s = calibration::write_survey_map(o.output, *result); !s) return fail(ctx, s.error());

  calibration::print_survey_report(ctx.out, *result);
  std::optional<calibration::MapComparison> comparison;
  if (reference) {
    auto c = calibration::compare_maps(result->map, *reference);
    if (!c) return fail(ctx, c.error());
    comparison = std::move(*c);
    ctx.out << "\n";
    calibration::print_comparison_report(ctx.out, *comparison);
  }
  if (!o.picture.empty()) {
    Status s = calibration::write_survey_picture(o.picture, *result, reference ? &*reference : nullptr,
                                                 comparison ? &*comparison : nullptr);
    if (!s) return fail(ctx, s.error());
  }

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ctx.err << "vlp-admin: calibrate: wrote " << o.output << ": " << result->map.leds.size() << " LEDs of '"
          << result->map.building << "' from " << result->counts.used << " of " << result->counts.detections
          << " detections in " << stats.frames << " frames (" << stats.crops << " crops decoded)"
          << (o.picture.empty() ? "" : ", picture " + o.picture) << ", " << format_fixed(seconds, 1) << " s"
          << (result->warnings.empty() ? "" : "; " + std::to_string(result->warnings.size()) + " warning(s) above")
          << "\n";
  return kExitOk;
}

}  // namespace

void register_calibrate_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "build the LED map from a survey recording (frames + slam.csv), report it, optionally compare");
  cmd->add_option("SURVEY", o->survey, "survey recording folder")->required();
  cmd->add_option("-o,--output", o->output, "map.json to write (atomically)")->required();
  cmd->add_option("--building", o->building, "building name for the map (default: the recording's)");
  cmd->add_option("--led-count", o->led_count, "number of LEDs in the building, if known")
      ->check(CLI::Range(std::size_t{1}, kMaxLedsPerMap));
  o->height_option = cmd->add_option("--ceiling-height-m", o->ceiling_height_m,
                                     "height of the LED discs in the map frame (each LED's diameter is estimated)");
  o->diameter_option = cmd->add_option("--led-diameter-m", o->led_diameter_m,
                                       "diameter of the LED discs (each LED's height is estimated)")
                           ->check(CLI::Range(kMinLedDiameterM, kMaxLedDiameterM));
  o->height_option->excludes(o->diameter_option);
  cmd->add_option("--picture", o->picture, "write a PNG of the survey to check before uploading");
  cmd->add_option("--compare", o->compare, "reference map.json: match LEDs and report position and distance errors");
  cmd->add_option("--threads", o->threads, "decoding threads")
      ->check(CLI::Range(1, calibration::kMaxDecodeThreads))
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "no progress lines");
  cmd->callback([&ctx, o] { ctx.action = [&ctx, o] { return calibrate(ctx, *o); }; });
}

}  // namespace vlp::admin
