#pragma once
// Offline replay: a recording through ROI extraction (full frames only),
// decoding, synchronization and solving, in robot-time order, with no
// network. vlp-replay and vlp-eval call this; it writes nothing itself.
//
// The positioning is the server's own: the same ROI extractor the SDK runs
// on board, decode_lights, and one RobotLocalizer fed the recording's
// frames, yaw and odometry (core/robot_localizer.h). Only the transport
// differs, and the localizer's answers do not depend on it, so a recording
// streamed to a server with `vlp-admin replay` gets the same answers.
//
// Robot-time order: frames, yaw and odometry are merged by the time each
// becomes available. A frame "arrives" after its readout (t_ns + rows *
// line_time + exposure), so the yaw and odometry logged up to then have
// arrived before it, as on a live robot; "now" for the localizer's waits
// is the arrival time of the latest frame.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/expected.h"
#include "core/frame_decoder.h"
#include "core/robot_localizer.h"
#include "core/roi_extractor.h"
#include "recording/recording_types.h"

namespace vlp::replay {

inline constexpr int kMaxReplayThreads = 64;
// Frames decoded together (in parallel) before their results are fed on.
// Fixed, so results do not depend on the thread count.
inline constexpr std::size_t kDecodeBatchFrames = 16;

struct ReplayOptions {
  SyncPolicy sync = SyncPolicy::kInterpolate;
  int threads = 1;
  bool use_floor = true;   // base_link on a flat floor at floor_z_m
  double floor_z_m = 0.0;
  double floor_sigma_m = 0.01;
  bool correct_yaw_bias = true;
  // Identification near the last fix, as the server does by default.
  HintConfig hint;
  FrameDecoderConfig decoder;
  RoiExtractorConfig roi;
};

struct ReplayStats {
  std::size_t frames = 0;          // distinct frame times
  std::size_t images = 0;          // frames.csv rows
  std::size_t full_frames = 0;     // images searched for ROIs
  std::size_t crops_decoded = 0;
  std::size_t crop_errors = 0;
  std::size_t lights = 0;
  std::size_t vlp_fixes = 0;
  std::size_t odom_positions = 0;
  std::map<std::string, std::size_t> no_fix_reasons;  // by to_string(NoFixReason)
  // Rows a writer would refuse (a value out of range), left out and counted
  // so that one bad row never costs the file.
  std::size_t rows_dropped = 0;
  std::vector<std::string> warnings;                  // e.g. first crop errors
  // The localizer's self-calibration at the end: mount tilt and disc scale,
  // and the yaw sensor's bias if multi-LED fixes gave one.
  MountCorrection mount;
  std::optional<double> yaw_bias_rad;
  double elapsed_s = 0.0;
};

struct ReplayResult {
  std::vector<PositionRow> positions;
  std::vector<DetectionRow> detections;
  ReplayStats stats;
};

// Fails on an invalid camera or mount in the recording, or an image that
// does not load (with the file's name); a crop the decoder refuses is
// counted and skipped.
Expected<ReplayResult> replay_recording(const Recording& recording, const ReplayOptions& options);

// The localizer configuration replay uses for `recording`.
LocalizerConfig localizer_config(const Recording& recording, const ReplayOptions& options);

}  // namespace vlp::replay
