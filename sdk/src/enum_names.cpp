// to_string for the public enums of types.h (Result's lives beside its
// mapping to the wire codes, result_mapping.cpp).
#include <vlp/types.h>

namespace vlp::sdk {

const char* to_string(SyncPolicy policy) {
  switch (policy) {
    case SyncPolicy::kServerDefault: return "server_default";
    case SyncPolicy::kFilter: return "filter";
    case SyncPolicy::kLatest: return "latest";
    case SyncPolicy::kInterpolate: return "interpolate";
  }
  return "?";
}

const char* to_string(CropEncoding encoding) {
  switch (encoding) {
    case CropEncoding::kPng: return "png";
    case CropEncoding::kGray8SubZstd: return "gray8_sub_zstd";
  }
  return "?";
}

// The strings of the recording format's yaw.csv and positions.csv.
const char* to_string(YawSource source) {
  switch (source) {
    case YawSource::kImu: return "imu";
    case YawSource::kImuMag: return "imu_mag";
    case YawSource::kOdom: return "odom";
    case YawSource::kFused: return "fused";
  }
  return "?";
}

const char* to_string(PositionSource source) {
  switch (source) {
    case PositionSource::kUnspecified: return "unspecified";
    case PositionSource::kVlp: return "vlp";
    case PositionSource::kOdom: return "odom";
    case PositionSource::kFused: return "fused";
  }
  return "?";
}

const char* to_string(NoFixReason reason) {
  switch (reason) {
    case NoFixReason::kUnspecified: return "unspecified";
    case NoFixReason::kNoLight: return "no light";
    case NoFixReason::kUnknownLed: return "unknown LED";
    case NoFixReason::kAmbiguousLed: return "ambiguous LED";
    case NoFixReason::kLedCutOff: return "LED cut off";
    case NoFixReason::kNoYaw: return "no yaw";
    case NoFixReason::kSolverFailed: return "solver failed";
    case NoFixReason::kNoMap: return "no map";
    case NoFixReason::kBadImage: return "bad image";
    case NoFixReason::kSurvey: return "survey";
  }
  return "?";
}

const char* to_string(ConnectionState state) {
  switch (state) {
    case ConnectionState::kDisconnected: return "disconnected";
    case ConnectionState::kConnecting: return "connecting";
    case ConnectionState::kConnected: return "connected";
    case ConnectionState::kBackoff: return "backoff";
    case ConnectionState::kStopped: return "stopped";
  }
  return "?";
}

}  // namespace vlp::sdk
