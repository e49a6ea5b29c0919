#include "recording/recording_reader.h"

#include <span>
#include <system_error>

#include "codec/png_header.h"
#include "recording/map_file.h"
#include "recording/recording_csv.h"
#include "recording/recording_json.h"
#include "recording/recording_paths.h"
#include "recording/text_file.h"

namespace vlp {
namespace {

// Reads an optional file: absent is fine unless `required`, any other
// failure (unreadable, malformed) is an error either way.
template <typename T, typename Read>
Status read_optional(const std::filesystem::path& path, bool required, Read read, T& out, bool& present) {
  std::error_code ec;
  present = std::filesystem::exists(path, ec);
  if (!present) {
    if (!required) return Status::Ok();
    return make_error(ErrorCode::kNotFound, path.string() + ": required file is missing");
  }
  auto value = read(path);
  if (!value) return value.error();
  out = std::move(*value);
  return Status::Ok();
}

}  // namespace

Expected<Recording> read_recording(const std::filesystem::path& dir, const RecordingReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return make_error(ErrorCode::kNotFound, dir.string() + ": not a recording (no such folder)");
  }
  Recording recording;
  recording.dir = dir;
  bool present = false;
  if (Status s = read_optional(dir / kRecordingJsonName, true, &read_recording_json, recording.meta, present); !s) {
    return s.error();
  }
  LedMap map;
  const auto read_map = [](const std::filesystem::path& p) { return read_map_file(p); };
  if (Status s = read_optional(dir / kMapJsonName, options.require_map, read_map, map, present); !s) {
    return s.error();
  }
  if (present) {
    recording.map = std::move(map);
  }
  if (Status s = read_optional(dir / kFramesCsvName, true, &read_frames_csv, recording.frames, present); !s) {
    return s.error();
  }
  if (Status s = read_optional(dir / kYawCsvName, options.require_yaw, &read_yaw_csv, recording.yaw, present); !s) {
    return s.error();
  }
  if (Status s = read_optional(dir / kOdomCsvName, false, &read_odom_csv, recording.odom, present); !s) {
    return s.error();
  }
  if (Status s = read_optional(dir / kSlamCsvName, false, &read_pose_csv, recording.slam, present); !s) {
    return s.error();
  }
  if (Status s = read_optional(dir / kTruthCsvName, false, &read_pose_csv, recording.truth, present); !s) {
    return s.error();
  }
  return recording;
}

Expected<GrayImage> load_frame_image(const Recording& recording, const FrameRow& frame, const PngLimits& limits) {
  // Rows from read_recording were checked already; rows built by a caller not.
  if (auto problem = recording_path_problem(frame.image)) {
    return make_error(ErrorCode::kInvalidArgument, "frame image '" + frame.image + "': " + *problem);
  }
  const std::filesystem::path path = recording.dir / frame.image;
  auto bytes = read_text_file(path, limits.max_bytes);
  if (!bytes) return bytes.error();
  const std::span<const std::uint8_t> data(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size());

  // The size check runs on the header, before decoding: an image that cannot
  // fit the sensor is not worth decoding.
  auto header = parse_png_header(data);
  if (!header) return make_error(header.error().code, path.string() + ": " + header.error().message);
  const CameraModel& camera = recording.meta.camera;
  const std::uint64_t right = std::uint64_t{header->width_px} + static_cast<std::uint64_t>(std::max(frame.roi_x, 0));
  const std::uint64_t bottom = std::uint64_t{header->height_px} + static_cast<std::uint64_t>(std::max(frame.roi_y, 0));
  if (frame.roi_x < 0 || frame.roi_y < 0 || right > static_cast<std::uint64_t>(camera.width_px) ||
      bottom > static_cast<std::uint64_t>(camera.height_px)) {
    return make_error(ErrorCode::kInvalidArgument,
                      path.string() + ": wrong image size: " + std::to_string(header->width_px) + "x" +
                          std::to_string(header->height_px) + " at roi (" + std::to_string(frame.roi_x) + ", " +
                          std::to_string(frame.roi_y) + ") does not fit the " + std::to_string(camera.width_px) +
                          "x" + std::to_string(camera.height_px) + " sensor of recording.json");
  }
  auto image = decode_png_gray8(data, limits);
  if (!image) return make_error(image.error().code, path.string() + ": " + image.error().message);
  return image;
}

}  // namespace vlp
