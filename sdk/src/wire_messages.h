#pragma once
// The SDK's values <-> vlp.v1 messages, and messages -> framed bytes ready
// to write. Kept in this one file so the public types never meet protobuf.

#include <cstdint>
#include <string>
#include <vector>

#include <vlp/client.h>
#include <vlp/types.h>

#include "core/camera_model.h"
#include "core/expected.h"
#include "proto/framing.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::sdk::internal {

// A whole wire frame (header + body).
using WireBytes = std::vector<std::uint8_t>;

CameraModel to_core(const CameraIntrinsics& camera);
vlp::Mount to_core(const sdk::Mount& mount);

// `resume_token` is the same on all of one link's reconnects, so the server
// continues the session (Hello.resume_token); new_resume_token() makes one.
vlp::v1::Hello make_hello(const ClientConfig& config, const std::string& client_version,
                          const std::string& resume_token);
// 32 random hex digits.
std::string new_resume_token();
vlp::v1::Yaw make_yaw(std::int64_t t_ns, double yaw_rad, YawSource source);
vlp::v1::Odometry make_odometry(const Odometry& odometry);
vlp::v1::SlamPose make_slam_pose(const SlamPose& pose);

Position from_proto(const vlp::v1::Position& message);
NoFix from_proto(const vlp::v1::NoFix& message);

}  // namespace vlp::sdk::internal
