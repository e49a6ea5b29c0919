// vlp-admin survey status | finish | discard: a survey streamed to the
// server by a robot in a survey session (docs/calibration.md, "Streamed
// survey"). The server holds the detections and SLAM poses; `status` shows
// what it has so far, `finish` runs the same solver as `vlp-admin calibrate`
// on the server and prints the same report; with --upload the map becomes
// the building's next version, with -o it is written in the map-file
// format. `discard` ends a survey without a map.
#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "admin/text_table.h"
#include "calibration/map_comparison.h"
#include "calibration/survey_report.h"
#include "core/led_map.h"
#include "recording/map_file.h"
#include "recording/text_file.h"

namespace vlp::admin {
namespace {

struct FinishFlags {
  std::string building;
  bool upload = false;
  std::string output;
  double led_diameter_m = 0.0;
  double ceiling_height_m = 0.0;
  std::size_t led_count = 0;
  std::string compare;  // reference map.json
  CLI::Option* height_option = nullptr;
  CLI::Option* diameter_option = nullptr;
};

std::string percent(std::uint64_t part, std::uint64_t whole) {
  return whole == 0 ? "-" : format_fixed(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + " %";
}

std::string span_s(std::int64_t first_ns, std::int64_t last_ns) {
  return format_fixed(static_cast<double>(last_ns - first_ns) * 1e-9, 2) + " s";
}

// How much of the frames' time span the SLAM poses span (robot clock): a
// survey whose poses stop early places only the lights seen before.
std::string frame_span_covered(const v1::SurveyStatus& s) {
  if (s.frames() == 0 || s.slam_poses() == 0) return "-";
  const std::int64_t frames_ns = s.last_frame_t_ns() - s.first_frame_t_ns();
  const std::int64_t overlap_ns = std::min(s.last_frame_t_ns(), s.last_pose_t_ns()) -
                                  std::max(s.first_frame_t_ns(), s.first_pose_t_ns());
  if (frames_ns <= 0) return overlap_ns >= 0 ? "100.0 %" : "0.0 %";
  return percent(static_cast<std::uint64_t>(std::max<std::int64_t>(overlap_ns, 0)),
                 static_cast<std::uint64_t>(frames_ns));
}

int status(CommandContext& ctx, const std::string& building) {
  v1::AdminRequest request;
  request.mutable_survey_status()->set_building(building);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  const v1::SurveyStatus& s = reply.survey_status();
  ctx.out << "survey of '" << s.building() << "' fed by robot '" << s.robot_id() << "' ("
          << (s.robot_connected() ? "connected" : "not connected") << ")\n";
  using A = Table::Align;
  Table table({{"METRIC"}, {"VALUE", A::kRight}});
  table.add_row({"frames", std::to_string(s.frames())});
  table.add_row({"frames span (robot clock)", s.frames() ? span_s(s.first_frame_t_ns(), s.last_frame_t_ns()) : "-"});
  table.add_row({"detections (lights of every kind)", std::to_string(s.detections())});
  table.add_row({"modulated detections", std::to_string(s.modulated())});
  table.add_row({"  with a SLAM pose (placeable)",
                 std::to_string(s.modulated_with_pose()) + " (" + percent(s.modulated_with_pose(), s.modulated()) + ")"});
  table.add_row({"SLAM poses", std::to_string(s.slam_poses())});
  table.add_row({"poses span", s.slam_poses() ? span_s(s.first_pose_t_ns(), s.last_pose_t_ns()) : "-"});
  table.add_row({"frames span covered by poses", frame_span_covered(s)});
  table.add_row({"distance driven (m)", format_fixed(s.distance_driven_m(), 2)});
  table.add_row({"LEDs found so far", std::to_string(s.leds_found())});
  table.add_row({"memory held (MiB)", format_fixed(static_cast<double>(s.memory_bytes()) / (1 << 20), 1) + " of " +
                                          format_fixed(static_cast<double>(s.memory_cap_bytes()) / (1 << 20), 1)});
  table.add_row({"resumed after a restart", s.resumed() ? "yes" : "no"});
  table.add_row({"closes when idle for (s)", std::to_string(s.idle_timeout_s())});
  table.print(ctx.out);
  if (s.leds_size() > 0) {
    ctx.out << "\nprovisional LEDs (distinct frequencies so far; positions come with 'survey finish'):\n";
    Table leds({{"#", A::kRight}, {"FREQUENCY (Hz)", A::kRight}});
    for (const v1::Led& l : s.leds()) leds.add_row({std::to_string(l.id()), format_fixed(l.frequency_hz(), 2)});
    leds.print(ctx.out);
  }
  return kExitOk;
}

int discard(CommandContext& ctx, const std::string& building) {
  v1::AdminRequest request;
  request.mutable_survey_discard()->set_building(building);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  const v1::SurveyStatus& s = reply.survey_status();
  ctx.out << "discarded the survey of '" << s.building() << "' fed by robot '" << s.robot_id() << "': " << s.frames()
          << " frames, " << s.detections() << " detections, " << s.slam_poses() << " SLAM poses, " << s.leds_found()
          << " LEDs found\n";
  if (s.robot_connected()) {
    ctx.err << "vlp-admin: survey discard: robot '" << s.robot_id()
            << "' was still connected; its further survey input is refused\n";
  }
  return kExitOk;
}

int finish(CommandContext& ctx, const FinishFlags& f) {
  if (f.height_option->count() == f.diameter_option->count()) {
    ctx.err << "vlp-admin: survey finish: give exactly one of --ceiling-height-m and --led-diameter-m\n";
    return kExitUsage;
  }
  std::optional<LedMap> reference;
  if (!f.compare.empty()) {
    // Read first: a typo in the reference path should not cost a finish.
    auto ref = read_map_file(f.compare, MapValidationOptions{0.0, 0.0});
    if (!ref) {
      ctx.err << "vlp-admin: survey finish: " << ref.error().message << "\n";
      return kExitBadFile;
    }
    reference = std::move(*ref);
  }
  v1::AdminRequest request;
  v1::SurveyFinish* finish = request.mutable_survey_finish();
  finish->set_building(f.building);
  finish->set_upload(f.upload);
  if (f.diameter_option->count()) finish->set_led_diameter_m(f.led_diameter_m);
  if (f.height_option->count()) finish->set_ceiling_height_m(f.ceiling_height_m);
  finish->set_led_count(static_cast<std::uint32_t>(f.led_count));
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  const v1::SurveyFinished& done = reply.survey_finished();
  ctx.out << done.report();
  // The server's text is checked like any map file before it is used.
  auto parsed = parse_map_json(done.map_file_json(), "the server's surveyed map");
  if (!parsed) {
    ctx.err << "vlp-admin: " << parsed.error().message << "\n";
    return kExitConnection;
  }
  if (reference) {
    auto comparison = calibration::compare_maps(*parsed, *reference);
    if (!comparison) {
      ctx.err << "vlp-admin: survey finish: " << comparison.error().message << "\n";
      return kExitBadFile;
    }
    ctx.out << "\n";
    calibration::print_comparison_report(ctx.out, *comparison);
  }
  if (!f.output.empty()) {
    if (Status s = write_file_atomically(f.output, done.map_file_json()); !s) {
      ctx.err << "vlp-admin: " << s.error().message << "\n";
      return kExitBadFile;
    }
  }
  ctx.err << "vlp-admin: survey finish: " << done.map().leds_size() << " LEDs of '" << f.building << "' from "
          << done.detections_used() << " of " << done.detections() << " detections in " << done.frames()
          << " frames" << (f.output.empty() ? "" : ", wrote " + f.output)
          << (done.warnings_size() == 0 ? "" : "; " + std::to_string(done.warnings_size()) + " warning(s) above")
          << "\n";
  if (done.uploaded()) {
    ctx.out << "uploaded map of '" << done.stored().building() << "': version " << done.stored().version() << ", "
            << done.stored().led_count() << " LEDs\n";
  } else {
    ctx.err << "vlp-admin: survey finish: not uploaded; the survey of '" << f.building
            << "' goes on (--upload makes this its next map version and ends it)\n";
  }
  return kExitOk;
}

}  // namespace

void register_survey_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* survey =
      app.add_subcommand("survey", "a survey streamed to the server by a robot: status, finish, discard");
  survey->require_subcommand(1);

  auto building = std::make_shared<std::string>();
  CLI::App* st = survey->add_subcommand("status", "frames, detections, pose coverage and LEDs found so far");
  st->add_option("BUILDING", *building, "building name")->required();
  st->callback([&ctx, building] { ctx.action = [&ctx, building] { return status(ctx, *building); }; });

  auto discarded = std::make_shared<std::string>();
  CLI::App* dis = survey->add_subcommand("discard", "end the survey without a map (its detections are dropped)");
  dis->add_option("BUILDING", *discarded, "building name")->required();
  dis->callback([&ctx, discarded] { ctx.action = [&ctx, discarded] { return discard(ctx, *discarded); }; });

  auto f = std::make_shared<FinishFlags>();
  CLI::App* fin = survey->add_subcommand(
      "finish", "build the map from the survey on the server (as calibrate does); --upload stores it");
  fin->add_option("BUILDING", f->building, "building name")->required();
  fin->add_flag("--upload", f->upload, "make the map the building's next version and end the survey");
  fin->add_option("-o,--output", f->output, "also write the map (map-file format, with statistics) to FILE");
  f->height_option = fin->add_option("--ceiling-height-m", f->ceiling_height_m,
                                     "height of the LED discs in the map frame (each LED's diameter is estimated)");
  f->diameter_option = fin->add_option("--led-diameter-m", f->led_diameter_m,
                                       "diameter of the LED discs (each LED's height is estimated)")
                           ->check(CLI::Range(kMinLedDiameterM, kMaxLedDiameterM));
  f->height_option->excludes(f->diameter_option);
  fin->add_option("--led-count", f->led_count, "number of LEDs in the building, if known")
      ->check(CLI::Range(std::size_t{1}, kMaxLedsPerMap));
  fin->add_option("--compare", f->compare,
                  "reference map.json: match LEDs and report position and distance errors (as calibrate)");
  fin->callback([&ctx, f] { ctx.action = [&ctx, f] { return finish(ctx, *f); }; });
}

}  // namespace vlp::admin
