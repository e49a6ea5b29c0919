#pragma once
// Checks of a survey session's SlamPose that are cheap enough for the I/O
// thread: finite values within named ranges. Time order is checked by the
// building's survey itself (survey_state.h), because it must hold across a
// reconnect of the robot, which a per-session check cannot see.
//
// Thread safety: pure functions.

#include <optional>

#include "server/client_message.h"

namespace vlp::server {

// A building is a few hundred metres across; anything beyond this is a
// SLAM frame gone wrong, not a place.
inline constexpr double kMaxSurveyCoordinateM = 100'000.0;
// SLAM yaw may be unwrapped, but not by thousands of turns.
inline constexpr double kMaxSurveyYawRad = 10'000.0;

// nullopt: accepted. Not fatal: the session goes on.
std::optional<Refusal> check_slam_pose(const v1::SlamPose& pose);

// SlamPose on a positioning session: a clear "wrong mode" refusal.
Refusal slam_pose_outside_survey();

}  // namespace vlp::server
