#include "server/survey_checks.h"

#include <cmath>
#include <string>

#include "server/sensor_checks.h"

namespace vlp::server {
namespace {

std::optional<Refusal> check_value(const char* field, double value, double limit, std::int64_t t_ns) {
  if (std::isfinite(value) && std::abs(value) <= limit) return std::nullopt;
  return Refusal{v1::RESULT_CODE_INVALID_VALUE,
                 std::string("SlamPose at t_ns ") + std::to_string(t_ns) + ": " + field + " " + std::to_string(value) +
                     " is not a finite value within +-" + std::to_string(limit),
                 0, false};
}

}  // namespace

std::optional<Refusal> check_slam_pose(const v1::SlamPose& pose) {
  if (auto r = check_wire_time("SlamPose", pose.t_ns())) return r;
  if (auto r = check_value("x_m", pose.x_m(), kMaxSurveyCoordinateM, pose.t_ns())) return r;
  if (auto r = check_value("y_m", pose.y_m(), kMaxSurveyCoordinateM, pose.t_ns())) return r;
  if (auto r = check_value("z_m", pose.z_m(), kMaxSurveyCoordinateM, pose.t_ns())) return r;
  return check_value("yaw_rad", pose.yaw_rad(), kMaxSurveyYawRad, pose.t_ns());
}

Refusal slam_pose_outside_survey() {
  return Refusal{v1::RESULT_CODE_INVALID_VALUE,
                 "SlamPose on a positioning session; SLAM poses belong to survey sessions (Hello.mode "
                 "SESSION_MODE_SURVEY)",
                 0, false};
}

}  // namespace vlp::server
