#include "server/handshake.h"

#include <cmath>

#include "proto/conversions.h"
#include "proto/framing.h"

namespace vlp::server {
namespace {

Refusal refuse(v1::ResultCode code, std::string message) { return Refusal{code, std::move(message), 0, true}; }

// Ids end up in logs and admin listings: printable ASCII only.
bool printable(std::string_view s) {
  for (unsigned char c : s) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

}  // namespace

std::variant<AcceptedHello, Refusal> check_hello(const v1::Hello& hello, SyncPolicy default_policy) {
  if (hello.protocol_version() != proto::kProtocolVersion) {
    return refuse(v1::RESULT_CODE_UNSUPPORTED_VERSION,
                  "Hello.protocol_version " + std::to_string(hello.protocol_version()) +
                      " is not supported; this server speaks " + std::to_string(proto::kProtocolVersion));
  }
  if (hello.robot_id().empty()) return refuse(v1::RESULT_CODE_INVALID_VALUE, "Hello.robot_id is empty");
  if (hello.robot_id().size() > kMaxRobotIdBytes || !printable(hello.robot_id())) {
    return refuse(v1::RESULT_CODE_INVALID_VALUE, "Hello.robot_id must be 1.." + std::to_string(kMaxRobotIdBytes) +
                                                     " printable ASCII characters (got " +
                                                     std::to_string(hello.robot_id().size()) + " bytes)");
  }
  if (hello.building().empty() || hello.building().size() > proto::kMaxBuildingNameBytes ||
      !printable(hello.building())) {
    return refuse(v1::RESULT_CODE_UNKNOWN_BUILDING, "Hello.building must be 1.." +
                                                        std::to_string(proto::kMaxBuildingNameBytes) +
                                                        " printable ASCII characters");
  }
  if (hello.client_version().size() > kMaxClientVersionBytes) {
    return refuse(v1::RESULT_CODE_INVALID_VALUE, "Hello.client_version is longer than " +
                                                     std::to_string(kMaxClientVersionBytes) + " bytes");
  }
  if (!hello.has_camera()) return refuse(v1::RESULT_CODE_INVALID_CAMERA, "Hello.camera is missing");
  Expected<CameraModel> camera = proto::FromProto(hello.camera());
  if (!camera) return refuse(v1::RESULT_CODE_INVALID_CAMERA, "Hello.camera: " + camera.error().message);
  if (!hello.has_mount()) return refuse(v1::RESULT_CODE_INVALID_CAMERA, "Hello.mount is missing");
  Expected<Mount> mount = proto::FromProto(hello.mount());
  if (!mount) return refuse(v1::RESULT_CODE_INVALID_CAMERA, "Hello.mount: " + mount.error().message);

  AcceptedHello accepted;
  if (hello.sync_policy() == v1::SYNC_POLICY_UNSPECIFIED) {
    accepted.sync_policy = default_policy;
  } else {
    Expected<SyncPolicy> policy = proto::FromProto(hello.sync_policy());
    if (!policy) return refuse(v1::RESULT_CODE_INVALID_VALUE, "Hello.sync_policy: " + policy.error().message);
    accepted.sync_policy = *policy;
  }
  if (hello.flat_floor()) {
    if (!std::isfinite(hello.floor_z_m()) || std::abs(hello.floor_z_m()) > kMaxFloorHeightM) {
      return refuse(v1::RESULT_CODE_INVALID_VALUE,
                    "Hello.floor_z_m " + std::to_string(hello.floor_z_m()) + " is not a finite height within +-" +
                        std::to_string(kMaxFloorHeightM) + " m");
    }
    accepted.floor = FlatFloor{hello.floor_z_m(), kFloorHeightSigmaM};
  }
  switch (hello.mode()) {
    case v1::SESSION_MODE_UNSPECIFIED:
    case v1::SESSION_MODE_POSITIONING: accepted.mode = v1::SESSION_MODE_POSITIONING; break;
    case v1::SESSION_MODE_SURVEY: accepted.mode = v1::SESSION_MODE_SURVEY; break;
    default:
      return refuse(v1::RESULT_CODE_INVALID_VALUE, "Hello.mode " + std::to_string(hello.mode()) + " is unknown");
  }
  switch (hello.learning()) {
    case v1::LEARNING_USE_UNSPECIFIED:
    case v1::LEARNING_USE_CONTINUE: break;
    case v1::LEARNING_USE_FRESH:
      accepted.load_learning = false;
      accepted.may_continue = false;
      break;
    case v1::LEARNING_USE_EPHEMERAL:
      accepted.load_learning = false;
      accepted.store_learning = false;
      break;
    default:
      return refuse(v1::RESULT_CODE_INVALID_VALUE,
                    "Hello.learning " + std::to_string(hello.learning()) + " is unknown");
  }
  if (hello.resume_token().size() > kMaxResumeTokenBytes || !printable(hello.resume_token())) {
    return refuse(v1::RESULT_CODE_INVALID_VALUE, "Hello.resume_token must be at most " +
                                                     std::to_string(kMaxResumeTokenBytes) +
                                                     " printable ASCII characters");
  }
  accepted.resume_token = hello.resume_token();
  accepted.robot_id = hello.robot_id();
  accepted.building = hello.building();
  accepted.camera = *camera;
  accepted.mount = *mount;
  return accepted;
}

}  // namespace vlp::server
