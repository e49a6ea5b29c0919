#pragma once
// The robot's other sensors, simulated from the true trajectory: a yaw
// sensor with white noise and a drifting bias, wheel odometry that drifts
// (scale errors, a yaw-rate bias), ground truth, and for calibration surveys
// the poses an external SLAM would report.

#include <cstdint>
#include <vector>

#include "core/expected.h"
#include "core/pose.h"
#include "recording/recording_types.h"
#include "sim/trajectory.h"

namespace vlp::sim {

inline constexpr double kMaxSensorRateHz = 2000.0;

struct SensorNoiseParams {
  double yaw_rate_hz = 100.0;
  YawSource yaw_source = YawSource::kImu;
  double yaw_noise_sigma_rad = 0.0;          // white, per sample
  double yaw_bias_initial_rad = 0.0;
  double yaw_bias_walk_rad_per_sqrt_s = 0.0; // random walk of the bias
  double odom_rate_hz = 50.0;
  double odom_speed_scale_error = 0.0;       // measured v = (1 + e) v
  double odom_yaw_rate_scale_error = 0.0;    // measured w = (1 + e) w + bias
  double odom_yaw_rate_bias_radps = 0.0;
  double slam_rate_hz = 20.0;
  double slam_position_sigma_m = 0.015;      // per axis, white
  double slam_yaw_sigma_rad = 0.0087;        // 0.5 degree
};

Status validate(const SensorNoiseParams& params);

struct SensorStreams {
  std::vector<YawRow> yaw;     // map-frame yaw as the sensor reports it
  std::vector<OdomRow> odom;   // base_link in odom; odom = base_link at the first sample
  std::vector<PoseRow> truth;  // base_link in map, at frame times and at the odometry rate
  std::vector<PoseRow> slam;   // only if requested
};

// Samples from t = 0 to the trajectory's end (start_ns on the robot clock).
// frame_times_ns are added to the truth. Deterministic for `seed`.
Expected<SensorStreams> simulate_sensor_streams(const Trajectory& trajectory, const SensorNoiseParams& params,
                                                TimeNs start_ns, const std::vector<TimeNs>& frame_times_ns,
                                                bool with_slam, std::uint64_t seed);

}  // namespace vlp::sim
