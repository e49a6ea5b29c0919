#include "proto/conversions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include <google/protobuf/message_lite.h>

namespace vlp::proto {
namespace {

std::string str(double v) {
  // std::to_string prints NaN as "nan" and keeps six decimals, enough to
  // recognise the bad value in a message.
  return std::to_string(v);
}

Error invalid(std::string message) { return make_error(ErrorCode::kInvalidArgument, std::move(message)); }

// Prefixes a core validation message with the message it came from, so a
// robot's log says "Hello.camera: camera fx -1 px is not positive".
Error in_field(std::string_view field, const Error& error) {
  return Error{error.code, std::string(field) + ": " + error.message};
}

Status check_finite(std::string_view field, double value) {
  if (std::isfinite(value)) return Status::Ok();
  return invalid(std::string(field) + " is " + str(value) + ", not a finite number");
}

template <typename Repeated>
Status check_count(std::string_view field, const Repeated& values, int expected) {
  if (values.size() == expected) return Status::Ok();
  return invalid(std::string(field) + " has " + std::to_string(values.size()) + " values, expected " +
                 std::to_string(expected));
}

template <typename Repeated>
Status check_all_finite(std::string_view field, const Repeated& values) {
  for (int i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values.Get(i))) {
      return invalid(std::string(field) + "[" + std::to_string(i) + "] is " + str(values.Get(i)) +
                     ", not a finite number");
    }
  }
  return Status::Ok();
}

}  // namespace

// ---- camera and mount -------------------------------------------------------

v1::CameraModel ToProto(const CameraModel& camera) {
  v1::CameraModel out;
  // Negative sizes cannot be valid; they are sent as 0 so the receiver
  // refuses them instead of seeing a huge unsigned number.
  out.set_width_px(camera.width_px > 0 ? static_cast<std::uint32_t>(camera.width_px) : 0u);
  out.set_height_px(camera.height_px > 0 ? static_cast<std::uint32_t>(camera.height_px) : 0u);
  out.set_fx_px(camera.fx_px);
  out.set_fy_px(camera.fy_px);
  out.set_cx_px(camera.cx_px);
  out.set_cy_px(camera.cy_px);
  for (double k : camera.distortion) out.add_distortion(k);
  out.set_line_time_s(camera.line_time_s);
  out.set_exposure_s(camera.exposure_s);
  return out;
}

Expected<CameraModel> FromProto(const v1::CameraModel& camera) {
  // Bounds before the narrowing cast: a uint32 above INT_MAX would wrap.
  if (camera.width_px() == 0 || camera.width_px() > static_cast<std::uint32_t>(kMaxSensorWidthPx)) {
    return invalid("CameraModel.width_px " + std::to_string(camera.width_px()) + " outside 1.." +
                   std::to_string(kMaxSensorWidthPx));
  }
  if (camera.height_px() == 0 || camera.height_px() > static_cast<std::uint32_t>(kMaxSensorHeightPx)) {
    return invalid("CameraModel.height_px " + std::to_string(camera.height_px()) + " outside 1.." +
                   std::to_string(kMaxSensorHeightPx));
  }
  if (Status s = check_count("CameraModel.distortion", camera.distortion(), kDistortionCoefficients); !s.ok()) {
    return s.error();
  }
  CameraModel out;
  out.width_px = static_cast<int>(camera.width_px());
  out.height_px = static_cast<int>(camera.height_px());
  out.fx_px = camera.fx_px();
  out.fy_px = camera.fy_px();
  out.cx_px = camera.cx_px();
  out.cy_px = camera.cy_px();
  for (int i = 0; i < kDistortionCoefficients; ++i) out.distortion[static_cast<std::size_t>(i)] = camera.distortion(i);
  out.line_time_s = camera.line_time_s();
  out.exposure_s = camera.exposure_s();
  // The core's validate() checks finiteness and every range, and names the
  // field; only the message name is added.
  if (Status s = validate(out); !s.ok()) return in_field("CameraModel", s.error());
  return out;
}

v1::Mount ToProto(const Mount& mount) {
  v1::Mount out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.add_rotation(mount.rotation(r, c));
  }
  for (int i = 0; i < 3; ++i) out.add_translation_m(mount.translation_m[i]);
  return out;
}

Expected<Mount> FromProto(const v1::Mount& mount) {
  if (Status s = check_count("Mount.rotation", mount.rotation(), kRotationElements); !s.ok()) return s.error();
  if (Status s = check_count("Mount.translation_m", mount.translation_m(), kTranslationElements); !s.ok()) {
    return s.error();
  }
  if (Status s = check_all_finite("Mount.rotation", mount.rotation()); !s.ok()) return s.error();
  if (Status s = check_all_finite("Mount.translation_m", mount.translation_m()); !s.ok()) return s.error();
  Mount out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.rotation(r, c) = mount.rotation(3 * r + c);
  }
  for (int i = 0; i < 3; ++i) out.translation_m[i] = mount.translation_m(i);
  if (Status s = validate(out); !s.ok()) return in_field("Mount", s.error());
  return out;
}

// ---- LED map ----------------------------------------------------------------

v1::Led ToProto(const Led& led) {
  v1::Led out;
  out.set_id(led.id);
  out.set_frequency_hz(led.frequency_hz);
  out.set_x_m(led.position_m.x());
  out.set_y_m(led.position_m.y());
  out.set_z_m(led.position_m.z());
  out.set_diameter_m(led.diameter_m);
  return out;
}

Expected<Led> FromProto(const v1::Led& led) {
  const std::string name = "Led (id " + std::to_string(led.id()) + ")";
  const std::pair<const char*, double> fields[] = {{".frequency_hz", led.frequency_hz()},
                                                   {".x_m", led.x_m()},
                                                   {".y_m", led.y_m()},
                                                   {".z_m", led.z_m()},
                                                   {".diameter_m", led.diameter_m()}};
  for (const auto& [field, value] : fields) {
    if (Status s = check_finite(name + field, value); !s.ok()) return s.error();
  }
  Led out;
  out.id = led.id();
  out.frequency_hz = led.frequency_hz();
  out.position_m = Eigen::Vector3d(led.x_m(), led.y_m(), led.z_m());
  out.diameter_m = led.diameter_m();
  return out;
}

v1::LedMap ToProto(const LedMap& map, std::uint64_t version) {
  v1::LedMap out;
  out.set_building(map.building);
  out.mutable_leds()->Reserve(static_cast<int>(map.leds.size()));
  for (const Led& led : map.leds) *out.add_leds() = ToProto(led);
  out.set_version(version);
  return out;
}

Expected<LedMap> FromProto(const v1::LedMap& map, const MapValidationOptions& options) {
  if (map.building().empty()) return invalid("LedMap.building is empty");
  if (map.building().size() > kMaxBuildingNameBytes) {
    return invalid("LedMap.building is " + std::to_string(map.building().size()) + " bytes, more than " +
                   std::to_string(kMaxBuildingNameBytes));
  }
  if (static_cast<std::size_t>(map.leds_size()) > kMaxLedsPerMap) {
    return make_error(ErrorCode::kLimitExceeded, "LedMap.leds has " + std::to_string(map.leds_size()) +
                                                     " LEDs, more than " + std::to_string(kMaxLedsPerMap));
  }
  LedMap out;
  out.building = map.building();
  out.leds.reserve(static_cast<std::size_t>(map.leds_size()));
  for (int i = 0; i < map.leds_size(); ++i) {
    Expected<Led> led = FromProto(map.leds(i));
    if (!led.ok()) return in_field("LedMap.leds[" + std::to_string(i) + "]", led.error());
    out.leds.push_back(*led);
  }
  if (Status s = validate(out, options); !s.ok()) {
    return in_field("LedMap of building '" + out.building + "'", s.error());
  }
  return out;
}

// ---- synchronisation policy -------------------------------------------------

v1::SyncPolicy ToProto(SyncPolicy policy) {
  switch (policy) {
    case SyncPolicy::kFilter: return v1::SYNC_POLICY_FILTER;
    case SyncPolicy::kLatest: return v1::SYNC_POLICY_LATEST;
    case SyncPolicy::kInterpolate: return v1::SYNC_POLICY_INTERPOLATE;
  }
  return v1::SYNC_POLICY_UNSPECIFIED;
}

Expected<SyncPolicy> FromProto(v1::SyncPolicy policy) {
  switch (policy) {
    case v1::SYNC_POLICY_UNSPECIFIED:  // the documented server default
    case v1::SYNC_POLICY_INTERPOLATE: return SyncPolicy::kInterpolate;
    case v1::SYNC_POLICY_FILTER: return SyncPolicy::kFilter;
    case v1::SYNC_POLICY_LATEST: return SyncPolicy::kLatest;
    default: break;
  }
  return invalid("sync_policy " + std::to_string(static_cast<int>(policy)) + " is not a known SyncPolicy");
}

// ---- positions ----------------------------------------------------------------

const char* to_string(PositionSource source) {
  switch (source) {
    case PositionSource::kVlp: return "vlp";
    case PositionSource::kOdom: return "odom";
    case PositionSource::kFused: return "fused";
  }
  return "unknown";
}

v1::PositionSource ToProto(PositionSource source) {
  switch (source) {
    case PositionSource::kVlp: return v1::POSITION_SOURCE_VLP;
    case PositionSource::kOdom: return v1::POSITION_SOURCE_ODOM;
    case PositionSource::kFused: return v1::POSITION_SOURCE_FUSED;
  }
  return v1::POSITION_SOURCE_UNSPECIFIED;
}

Expected<PositionSource> FromProto(v1::PositionSource source) {
  switch (source) {
    case v1::POSITION_SOURCE_VLP: return PositionSource::kVlp;
    case v1::POSITION_SOURCE_ODOM: return PositionSource::kOdom;
    case v1::POSITION_SOURCE_FUSED: return PositionSource::kFused;
    default: break;
  }
  return invalid("Position.source " + std::to_string(static_cast<int>(source)) +
                 " is not VLP, ODOM or FUSED");
}

void ToProto(const PositionPayload& payload, v1::Position* out) {
  out->set_t_ns(payload.t_ns);
  out->set_x_m(payload.pose.x_m);
  out->set_y_m(payload.pose.y_m);
  out->set_z_m(payload.pose.z_m);
  out->set_yaw_rad(payload.pose.yaw_rad);
  out->clear_covariance();
  out->mutable_covariance()->Reserve(kCovarianceElements);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) out->add_covariance(payload.covariance(r, c));
  }
  out->set_source(ToProto(payload.source));
  out->clear_led_ids();
  for (std::uint32_t id : payload.led_ids) out->add_led_ids(id);
}

Expected<PositionPayload> FromProto(const v1::Position& position) {
  const std::pair<const char*, double> fields[] = {{"Position.x_m", position.x_m()},
                                                   {"Position.y_m", position.y_m()},
                                                   {"Position.z_m", position.z_m()},
                                                   {"Position.yaw_rad", position.yaw_rad()}};
  for (const auto& [field, value] : fields) {
    if (Status s = check_finite(field, value); !s.ok()) return s.error();
  }
  if (Status s = check_count("Position.covariance", position.covariance(), kCovarianceElements); !s.ok()) {
    return s.error();
  }
  if (Status s = check_all_finite("Position.covariance", position.covariance()); !s.ok()) return s.error();
  if (position.led_ids_size() > kMaxLedIdsPerPosition) {
    return make_error(ErrorCode::kLimitExceeded, "Position.led_ids has " + std::to_string(position.led_ids_size()) +
                                                     " ids, more than " + std::to_string(kMaxLedIdsPerPosition));
  }
  Expected<PositionSource> source = FromProto(position.source());
  if (!source.ok()) return source.error();

  PositionPayload out;
  out.t_ns = position.t_ns();
  out.pose = Pose2{position.x_m(), position.y_m(), position.z_m(), position.yaw_rad()};
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) out.covariance(r, c) = position.covariance(6 * r + c);
  }
  // A covariance must be symmetric with non-negative variances; anything
  // else is a bug on the sending side that a consumer's filter would
  // silently turn into nonsense. The tolerance allows for rounding.
  for (int r = 0; r < 6; ++r) {
    if (out.covariance(r, r) < 0.0) {
      return invalid("Position.covariance[" + std::to_string(7 * r) + "] (variance " + std::to_string(r) + ") is " +
                     str(out.covariance(r, r)) + ", negative");
    }
    for (int c = r + 1; c < 6; ++c) {
      const double a = out.covariance(r, c), b = out.covariance(c, r);
      const double scale = std::max({1.0, std::abs(a), std::abs(b)});
      if (std::abs(a - b) > 1e-9 * scale) {
        return invalid("Position.covariance is not symmetric: element (" + std::to_string(r) + "," +
                       std::to_string(c) + ") is " + str(a) + " but (" + std::to_string(c) + "," +
                       std::to_string(r) + ") is " + str(b));
      }
    }
  }
  out.source = *source;
  out.led_ids.assign(position.led_ids().begin(), position.led_ids().end());
  return out;
}

// ---- bytes ------------------------------------------------------------------

Expected<std::string> serialize(const google::protobuf::MessageLite& message, std::size_t max_body_bytes) {
  const std::size_t bytes = message.ByteSizeLong();
  if (bytes > max_body_bytes || bytes > kAbsoluteMaxBodyBytes) {
    return make_error(ErrorCode::kLimitExceeded, message.GetTypeName() + " would be " + std::to_string(bytes) +
                                                     " bytes, more than the limit of " +
                                                     std::to_string(std::min<std::size_t>(max_body_bytes,
                                                                                          kAbsoluteMaxBodyBytes)));
  }
  std::string out;
  if (!message.SerializeToString(&out)) {
    return make_error(ErrorCode::kInternal, "could not serialise " + message.GetTypeName());
  }
  return out;
}

Status parse_into(std::span<const std::uint8_t> bytes, google::protobuf::MessageLite& message) {
  // The framing already bounds bodies; this guards direct callers (and the
  // int that protobuf's API takes).
  if (bytes.size() > kAbsoluteMaxBodyBytes) {
    return make_error(ErrorCode::kLimitExceeded, message.GetTypeName() + " body of " + std::to_string(bytes.size()) +
                                                     " bytes exceeds " + std::to_string(kAbsoluteMaxBodyBytes));
  }
  if (!message.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return make_error(ErrorCode::kParseError, "malformed " + message.GetTypeName() + " body (" +
                                                  std::to_string(bytes.size()) + " bytes)");
  }
  return Status::Ok();
}

}  // namespace vlp::proto
