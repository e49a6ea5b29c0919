#pragma once
// The session's edge, inbound: wire messages -> the pipelines' plain inputs
// (server/robot_inputs.h). The messages have passed SensorStreamChecks or
// check_slam_pose already; this only converts (and moves the crop bytes).
//
// Thread safety: pure functions.

#include "core/dead_reckoning.h"
#include "core/yaw_synchronizer.h"
#include "server/client_message.h"
#include "server/robot_inputs.h"

namespace vlp::server {

EncodedFrame from_wire(v1::Frame&& frame);
YawSample from_wire(const v1::Yaw& yaw);
OdomSample from_wire(const v1::Odometry& odometry);
SlamSample from_wire(const v1::SlamPose& pose);

}  // namespace vlp::server
