#pragma once
// File names of the recording format, and the check that keeps image paths
// from frames.csv inside the recording's folder.

#include <optional>
#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp {

inline constexpr std::string_view kRecordingJsonName = "recording.json";
inline constexpr std::string_view kMapJsonName = "map.json";
inline constexpr std::string_view kFramesCsvName = "frames.csv";
inline constexpr std::string_view kYawCsvName = "yaw.csv";
inline constexpr std::string_view kOdomCsvName = "odom.csv";
inline constexpr std::string_view kSlamCsvName = "slam.csv";
inline constexpr std::string_view kTruthCsvName = "truth.csv";
inline constexpr std::string_view kPositionsCsvName = "positions.csv";
inline constexpr std::string_view kDetectionsCsvName = "detections.csv";
inline constexpr std::string_view kImagesDirName = "images";

inline constexpr std::size_t kMaxImagePathBytes = 1024;

// Why `path` is not a safe relative file path inside a recording, or nullopt
// if it is: it must be non-empty, relative, use '/' separators, have no "."
// or ".." component, no empty component, and no control characters.
std::optional<std::string> recording_path_problem(std::string_view path);

}  // namespace vlp
