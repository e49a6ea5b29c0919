// vlp-replay: runs a recording through the positioning pipeline offline and
// writes positions.csv and detections.csv (../shared/recording-format.md);
// with --score, prints the accuracy tables against truth.csv.

#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "evaluation/recording_score.h"
#include "recording/recording_csv.h"
#include "recording/recording_paths.h"
#include "recording/recording_reader.h"
#include "tools/replay/replay.h"

int main(int argc, char** argv) {
  CLI::App app{"Replay a vlp recording offline: decode, synchronize, solve; write positions.csv and detections.csv"};
  std::string recording_dir, out_dir, sync = "interpolate";
  bool score = false, no_floor = false, no_yaw_bias = false;
  int threads = 1;
  double floor_z_m = 0.0;
  app.add_option("RECORDING", recording_dir, "recording folder")->required();
  app.add_option("--out", out_dir, "where to write positions.csv and detections.csv (default: the recording)");
  app.add_option("--sync", sync, "yaw synchronization policy")
      ->check(CLI::IsMember({"filter", "latest", "interpolate"}));
  app.add_flag("--score", score, "print accuracy tables against truth.csv and the map");
  app.add_option("--threads", threads, "decoding threads")->check(CLI::Range(1, vlp::replay::kMaxReplayThreads));
  app.add_option("--floor-z", floor_z_m, "base_link height of the flat floor in the map frame, m");
  app.add_flag("--no-floor", no_floor, "do not assume a flat floor (depth from disc size only)");
  app.add_flag("--no-yaw-bias", no_yaw_bias, "do not correct the yaw sensor with multi-LED fixes");
  CLI11_PARSE(app, argc, argv);

  vlp::RecordingReadOptions read_options;
  read_options.require_map = false;  // detections are still worth writing
  read_options.require_yaw = false;  // multi-LED frames need no yaw
  auto recording = vlp::read_recording(recording_dir, read_options);
  if (!recording) {
    std::fprintf(stderr, "vlp-replay: %s\n", recording.error().message.c_str());
    return 2;
  }
  if (!recording->map) std::fprintf(stderr, "vlp-replay: warning: no map.json, no LED can be identified\n");
  if (recording->yaw.empty()) std::fprintf(stderr, "vlp-replay: warning: no yaw.csv, single-LED frames cannot be solved\n");

  vlp::replay::ReplayOptions options;
  options.sync = vlp::parse_sync_policy(sync).value();
  options.threads = threads;
  options.use_floor = !no_floor;
  options.floor_z_m = floor_z_m;
  options.correct_yaw_bias = !no_yaw_bias;
  auto result = vlp::replay::replay_recording(*recording, options);
  if (!result) {
    std::fprintf(stderr, "vlp-replay: %s\n", result.error().message.c_str());
    return 1;
  }

  const std::filesystem::path out = out_dir.empty() ? std::filesystem::path(recording_dir) : std::filesystem::path(out_dir);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "vlp-replay: cannot create %s: %s\n", out.string().c_str(), ec.message().c_str());
    return 1;
  }
  const auto positions_path = out / vlp::kPositionsCsvName;
  const auto detections_path = out / vlp::kDetectionsCsvName;
  if (vlp::Status s = vlp::write_positions_csv(positions_path, result->positions); !s) {
    std::fprintf(stderr, "vlp-replay: %s\n", s.error().message.c_str());
    return 1;
  }
  if (vlp::Status s = vlp::write_detections_csv(detections_path, result->detections); !s) {
    std::fprintf(stderr, "vlp-replay: %s\n", s.error().message.c_str());
    return 1;
  }

  const vlp::replay::ReplayStats& st = result->stats;
  std::printf("replayed %zu frames (%zu images, %zu full frames searched, %zu crops decoded) in %.2f s, sync %s\n",
              st.frames, st.images, st.full_frames, st.crops_decoded, st.elapsed_s, sync.c_str());
  std::printf("positions: %zu vlp, %zu odom; lights found: %zu\n", st.vlp_fixes, st.odom_positions, st.lights);
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  std::printf("self-calibration from %d fixes: mount roll %+.3f deg (+-%.3f), pitch %+.3f deg (+-%.3f), "
              "disc scale %+.3f %% (+-%.3f); yaw sensor bias %s\n",
              st.mount.fixes_used, st.mount.roll_rad * kDeg, st.mount.roll_sigma_rad * kDeg,
              st.mount.pitch_rad * kDeg, st.mount.pitch_sigma_rad * kDeg, st.mount.diameter_scale * 100.0,
              st.mount.diameter_scale_sigma * 100.0,
              st.yaw_bias_rad ? (std::to_string(*st.yaw_bias_rad * kDeg) + " deg").c_str() : "not estimated");
  for (const auto& [reason, count] : st.no_fix_reasons) std::printf("  frames without a VLP fix, %s: %zu\n", reason.c_str(), count);
  if (st.crop_errors > 0) std::printf("crops refused by the decoder: %zu\n", st.crop_errors);
  for (const std::string& w : st.warnings) std::fprintf(stderr, "vlp-replay: warning: %s\n", w.c_str());
  std::printf("wrote %s and %s\n", positions_path.string().c_str(), detections_path.string().c_str());
  if (score) {
    const auto s = vlp::evaluation::score_recording(*recording, result->positions, result->detections);
    std::printf("\n%s", vlp::evaluation::format_recording_score(s).c_str());
  }
  return 0;
}
