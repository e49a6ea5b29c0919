#pragma once
// Validation of a robot's Hello, apart from its credentials and the
// building lookup (which need the store and run on the worker pool:
// authenticator.h, session.cpp). The order of the checks is the order a
// robot integrator fixes them in: protocol, identity, camera; then
// credentials, then the building's map.
//
// Thread safety: pure functions.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "core/camera_model.h"
#include "core/solver_common.h"
#include "core/yaw_synchronizer.h"
#include "server/client_message.h"

namespace vlp::server {

inline constexpr std::size_t kMaxRobotIdBytes = 128;
inline constexpr std::size_t kMaxClientVersionBytes = 128;
inline constexpr std::size_t kMaxResumeTokenBytes = 64;
inline constexpr double kMaxFloorHeightM = 1000.0;
// The flat-floor height is a measurement; this is its assumed 1 sigma.
inline constexpr double kFloorHeightSigmaM = 0.01;

struct AcceptedHello {
  std::string robot_id;
  std::string building;
  CameraModel camera;
  Mount mount;
  SyncPolicy sync_policy = SyncPolicy::kInterpolate;
  std::optional<FlatFloor> floor;
  v1::SessionMode mode = v1::SESSION_MODE_POSITIONING;
  // Hello.learning: whether the session starts from what the store kept for
  // this robot id and whether it stores what it learns (positioning only).
  bool load_learning = true;
  bool store_learning = true;
  // Hello.resume_token; false for Hello.learning FRESH, which must not
  // continue an earlier pipeline (server/robot_continuity.h).
  std::string resume_token;
  bool may_continue = true;
};

// The Hello's form; its credentials are the authenticator's
// (authenticator.h), checked next on the worker pool.
std::variant<AcceptedHello, Refusal> check_hello(const v1::Hello& hello, SyncPolicy default_policy);

}  // namespace vlp::server
