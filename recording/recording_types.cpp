#include "recording/recording_types.h"

namespace vlp {

const char* to_string(YawSource source) {
  switch (source) {
    case YawSource::kImu: return "imu";
    case YawSource::kImuMag: return "imu_mag";
    case YawSource::kOdom: return "odom";
    case YawSource::kFused: return "fused";
  }
  return "unknown";
}

std::optional<YawSource> yaw_source_from_string(std::string_view text) {
  if (text == "imu") return YawSource::kImu;
  if (text == "imu_mag") return YawSource::kImuMag;
  if (text == "odom") return YawSource::kOdom;
  if (text == "fused") return YawSource::kFused;
  return std::nullopt;
}

const char* to_string(PositionSource source) {
  switch (source) {
    case PositionSource::kVlp: return "vlp";
    case PositionSource::kOdom: return "odom";
    case PositionSource::kFused: return "fused";
  }
  return "unknown";
}

std::optional<PositionSource> position_source_from_string(std::string_view text) {
  if (text == "vlp") return PositionSource::kVlp;
  if (text == "odom") return PositionSource::kOdom;
  if (text == "fused") return PositionSource::kFused;
  return std::nullopt;
}

}  // namespace vlp
