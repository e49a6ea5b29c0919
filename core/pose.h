#pragma once
// Robot poses, their covariance, and the time stamps they hold for.
// Frames follow REP-105: `map` (LED map, fixed), `odom` (drifts, continuous),
// `base_link` (the robot). Angles follow REP-103 (yaw CCW about +z).

#include <cmath>
#include <cstdint>
#include <numbers>

#include <Eigen/Core>

namespace vlp {

// Robot-clock time in integer nanoseconds, as in the recording format.
using TimeNs = std::int64_t;

inline double ns_to_s(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }
inline TimeNs s_to_ns(double t_s) { return static_cast<TimeNs>(std::llround(t_s * 1e9)); }

// Wraps to (-pi, pi].
inline double wrap_angle_rad(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// base_link in a planar world frame with height: the robot drives on a floor,
// so roll and pitch are zero by assumption (the mount carries any camera tilt).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double yaw_rad = 0.0;
};

// 6x6 covariance in REP-103 order: x, y, z, roll, pitch, yaw.
using Covariance6 = Eigen::Matrix<double, 6, 6>;

// Roll and pitch are not observed by this system; their variance is reported
// as this large value, the usual convention for an unobserved axis.
inline constexpr double kUnobservedVariance = 1e6;

// a ∘ b: b expressed in a's frame, composed (planar, z added).
inline Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return Pose2{a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m, a.z_m + b.z_m,
               wrap_angle_rad(a.yaw_rad + b.yaw_rad)};
}

// The inverse of a planar pose: compose(a, inverse(a)) is the identity.
inline Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return Pose2{-(c * a.x_m + s * a.y_m), -(-s * a.x_m + c * a.y_m), -a.z_m, wrap_angle_rad(-a.yaw_rad)};
}

}  // namespace vlp
