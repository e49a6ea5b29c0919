#include "recording/recording_json.h"

#include <array>
#include <limits>

#include "recording/json_fields.h"
#include "recording/map_file.h"
#include "recording/text_file.h"

namespace vlp {
namespace {

constexpr std::string_view kRecordingFormat = "vlp-recording";
constexpr std::int64_t kRecordingVersion = 1;
constexpr std::array<std::string_view, 5> kKnownKeys = {"format", "version", "building", "camera", "mount"};

bool is_known_key(std::string_view key) {
  for (const auto known : kKnownKeys) {
    if (key == known) return true;
  }
  return false;
}

Status parse_camera(const nlohmann::json& json, const std::string& name, CameraModel& camera) {
  JsonFields fields(json, name, "camera.");
  camera.width_px = static_cast<int>(fields.integer("width", 1, kMaxSensorWidthPx));
  camera.height_px = static_cast<int>(fields.integer("height", 1, kMaxSensorHeightPx));
  camera.fx_px = fields.finite_number("fx");
  camera.fy_px = fields.finite_number("fy");
  camera.cx_px = fields.finite_number("cx");
  camera.cy_px = fields.finite_number("cy");
  fields.number_array("distortion", camera.distortion.data(), camera.distortion.size());
  camera.line_time_s = fields.finite_number("line_time_s");
  camera.exposure_s = fields.finite_number("exposure_s");
  if (!fields.status()) return fields.status();
  if (Status s = validate(camera); !s) return make_error(s.error().code, name + ": camera: " + s.error().message);
  return Status::Ok();
}

Status parse_mount(const nlohmann::json& json, const std::string& name, Mount& mount) {
  JsonFields fields(json, name, "mount.");
  fields.number_array("translation", mount.translation_m.data(), 3);
  const nlohmann::json* rotation = fields.array("rotation");
  if (!fields.status()) return fields.status();
  if (rotation->size() != 3) {
    fields.fail("rotation", ErrorCode::kParseError,
                "expected 3 rows of 3 numbers, got " + std::to_string(rotation->size()) + " rows");
    return fields.status();
  }
  for (int r = 0; r < 3; ++r) {
    // Each row read as a 3-number array of a one-key object, for the same messages.
    const nlohmann::json row_holder = {{"rotation[" + std::to_string(r) + "]", (*rotation)[static_cast<std::size_t>(r)]}};
    JsonFields row_fields(row_holder, name, "mount.");
    std::array<double, 3> row{};
    row_fields.number_array("rotation[" + std::to_string(r) + "]", row.data(), row.size());
    if (!row_fields.status()) return row_fields.status();
    for (int c = 0; c < 3; ++c) mount.rotation(r, c) = row[static_cast<std::size_t>(c)];
  }
  if (Status s = validate(mount); !s) return make_error(s.error().code, name + ": mount: " + s.error().message);
  return Status::Ok();
}

}  // namespace

Expected<RecordingMeta> parse_recording_json(std::string_view text, std::string_view source_name) {
  auto document = parse_json_document(text, source_name, kMaxRecordingJsonBytes);
  if (!document) return document.error();
  const std::string name(source_name);

  JsonFields root(*document, name);
  const std::string format = root.text("format", 64);
  if (root.status() && format != kRecordingFormat) {
    root.fail("format", ErrorCode::kParseError, "'" + format + "', expected '" + std::string(kRecordingFormat) + "'");
  }
  const std::int64_t version = root.integer("version", 0, std::numeric_limits<std::int32_t>::max());
  if (root.status() && version != kRecordingVersion) {
    root.fail("version", ErrorCode::kParseError, "unsupported version " + std::to_string(version) +
                                                     " (this reader knows " + std::to_string(kRecordingVersion) + ")");
  }
  RecordingMeta meta;
  meta.building = root.text("building", kMaxBuildingNameBytes);
  const nlohmann::json* camera = root.object("camera");
  const nlohmann::json* mount = root.object("mount");
  if (!root.status()) return root.status().error();
  if (Status s = parse_camera(*camera, name, meta.camera); !s) return s.error();
  if (Status s = parse_mount(*mount, name, meta.mount); !s) return s.error();
  for (const auto& [key, value] : document->items()) {
    if (!is_known_key(key)) meta.extra[key] = value;
  }
  return meta;
}

Expected<std::string> recording_json_to_string(const RecordingMeta& meta) {
  if (Status s = validate(meta.camera); !s) return make_error(s.error().code, "camera: " + s.error().message);
  if (Status s = validate(meta.mount); !s) return make_error(s.error().code, "mount: " + s.error().message);
  if (!meta.extra.is_object()) {
    return make_error(ErrorCode::kInvalidArgument,
                      std::string("extra must be a JSON object, is ") + json_type_name(meta.extra));
  }
  const CameraModel& c = meta.camera;
  nlohmann::ordered_json out;
  out["format"] = kRecordingFormat;
  out["version"] = kRecordingVersion;
  out["building"] = meta.building;
  out["camera"] = {{"width", c.width_px},       {"height", c.height_px},
                   {"fx", c.fx_px},             {"fy", c.fy_px},
                   {"cx", c.cx_px},             {"cy", c.cy_px},
                   {"distortion", c.distortion}, {"line_time_s", c.line_time_s},
                   {"exposure_s", c.exposure_s}};
  const Eigen::Vector3d& t = meta.mount.translation_m;
  const Eigen::Matrix3d& r = meta.mount.rotation;
  out["mount"] = {{"translation", {t.x(), t.y(), t.z()}},
                  {"rotation",
                   {{r(0, 0), r(0, 1), r(0, 2)}, {r(1, 0), r(1, 1), r(1, 2)}, {r(2, 0), r(2, 1), r(2, 2)}}}};
  for (const auto& [key, value] : meta.extra.items()) {
    if (!is_known_key(key)) out[key] = value;
  }
  return out.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

Expected<RecordingMeta> read_recording_json(const std::filesystem::path& path) {
  auto text = read_text_file(path, kMaxRecordingJsonBytes);
  if (!text) return text.error();
  return parse_recording_json(*text, path.string());
}

Status write_recording_json(const std::filesystem::path& path, const RecordingMeta& meta) {
  auto text = recording_json_to_string(meta);
  if (!text) return make_error(text.error().code, path.string() + ": " + text.error().message);
  return write_file_atomically(path, *text);
}

}  // namespace vlp
