#pragma once
// Loads a recording folder: recording.json, map.json and every CSV (not the
// images, which load_frame_image reads one at a time). The first problem
// found fails the whole read, with a message naming file, line and field.

#include <filesystem>

#include "codec/png_codec.h"
#include "core/expected.h"
#include "core/image.h"
#include "recording/recording_types.h"

namespace vlp {

struct RecordingReadOptions {
  // Replay and evaluation need both; a calibration survey has no map.
  bool require_map = true;
  bool require_yaw = true;
};

// kNotFound for a required file that is absent; otherwise the parser's error.
Expected<Recording> read_recording(const std::filesystem::path& dir, const RecordingReadOptions& options = {});

// Decodes frame.image (relative to recording.dir) to 8-bit gray and checks
// that it and its roi offset fit inside the sensor of recording.json
// ("wrong image size" otherwise).
Expected<GrayImage> load_frame_image(const Recording& recording, const FrameRow& frame,
                                     const PngLimits& limits = {});

}  // namespace vlp
