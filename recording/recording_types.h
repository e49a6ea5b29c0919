#pragma once
// The rows and metadata of a recording (../shared/recording-format.md) as
// plain values. Readers (recording_reader.h, *_csv.h) produce them already
// validated; writers (recording_writer.h) refuse rows that would break the
// format, so what we write we can always read back.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "core/pose.h"

namespace vlp {

// yaw.csv `source`: which sensor the yaw came from.
enum class YawSource { kImu, kImuMag, kOdom, kFused };
// "imu", "imu_mag", "odom", "fused" (the strings of the format).
const char* to_string(YawSource source);
std::optional<YawSource> yaw_source_from_string(std::string_view text);

// positions.csv `source`: how a position was obtained.
enum class PositionSource { kVlp, kOdom, kFused };
// "vlp", "odom", "fused".
const char* to_string(PositionSource source);
std::optional<PositionSource> position_source_from_string(std::string_view text);

// frames.csv: one camera frame or one ROI crop of a frame.
struct FrameRow {
  TimeNs t_ns = 0;    // start of exposure of sensor row 0
  std::string image;  // relative to the recording's folder, e.g. "images/000000.png"
  int roi_x = 0;      // the image's top-left pixel in the full sensor frame
  int roi_y = 0;
};

// yaw.csv
struct YawRow {
  TimeNs t_ns = 0;
  double yaw_rad = 0.0;
  YawSource source = YawSource::kImu;
};

// odom.csv (columns t_ns,x,y,yaw,vx,wz): base_link in the odom frame.
struct OdomRow {
  TimeNs t_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double vx_mps = 0.0;    // forward speed
  double wz_radps = 0.0;  // yaw rate
};

// slam.csv and truth.csv (columns t_ns,x,y,z,yaw): base_link in the map frame.
struct PoseRow {
  TimeNs t_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;
};

// positions.csv (columns t_ns,x,y,z,yaw,source,led_ids): a position a server
// or replay returned, base_link in the map frame.
struct PositionRow {
  TimeNs t_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;
  PositionSource source = PositionSource::kVlp;
  std::vector<std::uint32_t> led_ids;  // written ';'-separated, empty if none
};

// detections.csv (columns t_ns,image,led_id,frequency_hz,u,v,diameter_px):
// one light found in a frame, centre in full-sensor-frame pixels.
struct DetectionRow {
  TimeNs t_ns = 0;
  std::string image;
  std::optional<std::uint32_t> led_id;  // empty: no map LED matched
  double frequency_hz = 0.0;
  double u_px = 0.0;
  double v_px = 0.0;
  double diameter_px = 0.0;
};

// recording.json
struct RecordingMeta {
  std::string building;
  CameraModel camera;
  Mount mount;
  // Top-level keys this reader does not know (for example a simulator's
  // parameters), kept so that a tool that rewrites the file keeps them.
  // Always a JSON object.
  nlohmann::json extra = nlohmann::json::object();
};

// A whole recording except its images, which are loaded one at a time
// (load_frame_image in recording_reader.h). Optional streams whose file is
// absent are empty.
struct Recording {
  std::filesystem::path dir;
  RecordingMeta meta;
  std::optional<LedMap> map;  // map.json; absent for a calibration survey
  std::vector<FrameRow> frames;
  std::vector<YawRow> yaw;
  std::vector<OdomRow> odom;
  std::vector<PoseRow> slam;
  std::vector<PoseRow> truth;
};

}  // namespace vlp
