#pragma once
// recording.json: format tag, version, building, camera model and mount.
// Strict on what the format defines (core validate(CameraModel) and
// validate(Mount) run on the result); unknown top-level keys are kept in
// RecordingMeta::extra and written back.

#include <filesystem>
#include <string>
#include <string_view>

#include "core/expected.h"
#include "recording/recording_types.h"

namespace vlp {

inline constexpr std::size_t kMaxRecordingJsonBytes = 16u << 20;

// `source_name` starts every error, e.g.
// "rec/recording.json: field 'camera.fx': expected a number, got string".
Expected<RecordingMeta> parse_recording_json(std::string_view text, std::string_view source_name);

// Fails only if meta does not validate (so we never write what we cannot read).
Expected<std::string> recording_json_to_string(const RecordingMeta& meta);

Expected<RecordingMeta> read_recording_json(const std::filesystem::path& path);
Status write_recording_json(const std::filesystem::path& path, const RecordingMeta& meta);

}  // namespace vlp
