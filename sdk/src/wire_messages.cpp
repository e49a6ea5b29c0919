#include "sdk/src/wire_messages.h"

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>

#include "proto/conversions.h"

namespace vlp::sdk::internal {

CameraModel to_core(const CameraIntrinsics& camera) {
  CameraModel model;
  model.width_px = camera.width_px;
  model.height_px = camera.height_px;
  model.fx_px = camera.fx_px;
  model.fy_px = camera.fy_px;
  model.cx_px = camera.cx_px;
  model.cy_px = camera.cy_px;
  model.distortion = camera.distortion;
  model.line_time_s = camera.line_time_s;
  model.exposure_s = camera.exposure_s;
  return model;
}

vlp::Mount to_core(const sdk::Mount& mount) {
  vlp::Mount core;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) core.rotation(r, c) = mount.rotation[static_cast<std::size_t>(r * 3 + c)];
    core.translation_m(r) = mount.translation_m[static_cast<std::size_t>(r)];
  }
  return core;
}

namespace {

vlp::v1::SyncPolicy to_proto(SyncPolicy policy) {
  switch (policy) {
    case SyncPolicy::kServerDefault: return vlp::v1::SYNC_POLICY_UNSPECIFIED;
    case SyncPolicy::kFilter: return vlp::v1::SYNC_POLICY_FILTER;
    case SyncPolicy::kLatest: return vlp::v1::SYNC_POLICY_LATEST;
    case SyncPolicy::kInterpolate: return vlp::v1::SYNC_POLICY_INTERPOLATE;
  }
  return vlp::v1::SYNC_POLICY_UNSPECIFIED;
}

vlp::v1::YawSource to_proto(YawSource source) {
  switch (source) {
    case YawSource::kImu: return vlp::v1::YAW_SOURCE_IMU;
    case YawSource::kImuMag: return vlp::v1::YAW_SOURCE_IMU_MAG;
    case YawSource::kOdom: return vlp::v1::YAW_SOURCE_ODOM;
    case YawSource::kFused: return vlp::v1::YAW_SOURCE_FUSED;
  }
  return vlp::v1::YAW_SOURCE_UNSPECIFIED;
}

PositionSource from_proto(vlp::v1::PositionSource source) {
  switch (source) {
    case vlp::v1::POSITION_SOURCE_VLP: return PositionSource::kVlp;
    case vlp::v1::POSITION_SOURCE_ODOM: return PositionSource::kOdom;
    case vlp::v1::POSITION_SOURCE_FUSED: return PositionSource::kFused;
    default: return PositionSource::kUnspecified;
  }
}

NoFixReason from_proto(vlp::v1::NoFixReason reason) {
  switch (reason) {
    case vlp::v1::NO_FIX_REASON_NO_LIGHT: return NoFixReason::kNoLight;
    case vlp::v1::NO_FIX_REASON_UNKNOWN_LED: return NoFixReason::kUnknownLed;
    case vlp::v1::NO_FIX_REASON_AMBIGUOUS_LED: return NoFixReason::kAmbiguousLed;
    case vlp::v1::NO_FIX_REASON_LED_CUT_OFF: return NoFixReason::kLedCutOff;
    case vlp::v1::NO_FIX_REASON_NO_YAW: return NoFixReason::kNoYaw;
    case vlp::v1::NO_FIX_REASON_SOLVER_FAILED: return NoFixReason::kSolverFailed;
    case vlp::v1::NO_FIX_REASON_NO_MAP: return NoFixReason::kNoMap;
    case vlp::v1::NO_FIX_REASON_BAD_IMAGE: return NoFixReason::kBadImage;
    case vlp::v1::NO_FIX_REASON_SURVEY: return NoFixReason::kSurvey;
    default: return NoFixReason::kUnspecified;
  }
}

}  // namespace

std::string new_resume_token() {
  std::random_device random;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 4; ++i) {
    std::uint32_t bits = random();
    for (int j = 0; j < 8; ++j, bits >>= 4) token.push_back(kHex[bits & 0xf]);
  }
  return token;
}

vlp::v1::Hello make_hello(const ClientConfig& config, const std::string& client_version,
                          const std::string& resume_token) {
  vlp::v1::Hello hello;
  hello.set_protocol_version(proto::kProtocolVersion);
  hello.set_robot_id(config.robot_id);
  hello.set_building(config.building);
  hello.set_credentials(config.credentials);
  // Camera and mount go through the core types so the one ToProto of the
  // protocol module (proto/conversions.h) defines their wire form.
  *hello.mutable_camera() = proto::ToProto(to_core(config.camera));
  *hello.mutable_mount() = proto::ToProto(to_core(config.mount));
  hello.set_sync_policy(to_proto(config.sync_policy));
  hello.set_flat_floor(config.floor_z_m.has_value());
  hello.set_floor_z_m(config.floor_z_m.value_or(0.0));
  hello.set_mode(config.mode == SessionMode::kSurvey ? vlp::v1::SESSION_MODE_SURVEY
                                                      : vlp::v1::SESSION_MODE_POSITIONING);
  switch (config.learning) {
    case LearningUse::kContinue: hello.set_learning(vlp::v1::LEARNING_USE_CONTINUE); break;
    case LearningUse::kFresh: hello.set_learning(vlp::v1::LEARNING_USE_FRESH); break;
    case LearningUse::kEphemeral: hello.set_learning(vlp::v1::LEARNING_USE_EPHEMERAL); break;
  }
  hello.set_client_version(client_version);
  hello.set_resume_token(resume_token);
  return hello;
}

vlp::v1::Yaw make_yaw(std::int64_t t_ns, double yaw_rad, YawSource source) {
  vlp::v1::Yaw yaw;
  yaw.set_t_ns(t_ns);
  yaw.set_yaw_rad(yaw_rad);
  yaw.set_source(to_proto(source));
  return yaw;
}

vlp::v1::Odometry make_odometry(const Odometry& odometry) {
  vlp::v1::Odometry message;
  message.set_t_ns(odometry.t_ns);
  message.set_x_m(odometry.x_m);
  message.set_y_m(odometry.y_m);
  message.set_yaw_rad(odometry.yaw_rad);
  message.set_vx_mps(odometry.vx_mps);
  message.set_wz_radps(odometry.wz_radps);
  return message;
}

vlp::v1::SlamPose make_slam_pose(const SlamPose& pose) {
  vlp::v1::SlamPose message;
  message.set_t_ns(pose.t_ns);
  message.set_x_m(pose.x_m);
  message.set_y_m(pose.y_m);
  message.set_z_m(pose.z_m);
  message.set_yaw_rad(pose.yaw_rad);
  return message;
}

Position from_proto(const vlp::v1::Position& message) {
  Position position;
  position.frame_id = message.frame_id();
  position.t_ns = message.t_ns();
  position.x_m = message.x_m();
  position.y_m = message.y_m();
  position.z_m = message.z_m();
  position.yaw_rad = message.yaw_rad();
  // A covariance of the wrong size is left zero rather than half-filled.
  if (message.covariance_size() == static_cast<int>(position.covariance.size())) {
    std::copy(message.covariance().begin(), message.covariance().end(), position.covariance.begin());
  }
  position.source = from_proto(message.source());
  position.led_ids.assign(message.led_ids().begin(), message.led_ids().end());
  position.sync_gap_ns = message.sync_gap_ns();
  position.map_version = message.map_version();
  position.processing_ns = message.processing_ns();
  return position;
}

NoFix from_proto(const vlp::v1::NoFix& message) {
  NoFix no_fix;
  no_fix.frame_id = message.frame_id();
  no_fix.t_ns = message.t_ns();
  no_fix.reason = from_proto(message.reason());
  no_fix.message = message.message();
  return no_fix;
}

}  // namespace vlp::sdk::internal
