#include "sim/sensor_streams.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/random.h"

namespace vlp::sim {
namespace {

// Odometry is integrated at this fixed step between its output samples, so
// its drift does not depend on the output rate.
constexpr double kOdomIntegrationStepS = 0.001;

PoseRow pose_row(TimeNs t_ns, const Pose2& p) { return PoseRow{t_ns, p.x_m, p.y_m, p.z_m, p.yaw_rad}; }

std::vector<TimeNs> sample_times_ns(TimeNs start_ns, double duration_s, double rate_hz) {
  std::vector<TimeNs> times;
  const auto count = static_cast<std::size_t>(std::floor(duration_s * rate_hz)) + 1;
  times.reserve(count);
  for (std::size_t k = 0; k < count; ++k) times.push_back(start_ns + s_to_ns(static_cast<double>(k) / rate_hz));
  return times;
}

}  // namespace

Status validate(const SensorNoiseParams& p) {
  auto rate_ok = [](double r) { return std::isfinite(r) && r > 0.0 && r <= kMaxSensorRateHz; };
  if (!rate_ok(p.yaw_rate_hz) || !rate_ok(p.odom_rate_hz) || !rate_ok(p.slam_rate_hz))
    return make_error(ErrorCode::kInvalidArgument,
                      "sensor rates (yaw " + std::to_string(p.yaw_rate_hz) + ", odom " + std::to_string(p.odom_rate_hz) +
                          ", slam " + std::to_string(p.slam_rate_hz) + " Hz) must be in (0, " +
                          std::to_string(kMaxSensorRateHz) + "]");
  for (double v : {p.yaw_noise_sigma_rad, p.yaw_bias_walk_rad_per_sqrt_s, p.slam_position_sigma_m, p.slam_yaw_sigma_rad})
    if (!std::isfinite(v) || v < 0.0)
      return make_error(ErrorCode::kInvalidArgument, "sensor noise sigma " + std::to_string(v) + " is negative");
  for (double v : {p.yaw_bias_initial_rad, p.odom_speed_scale_error, p.odom_yaw_rate_scale_error,
                   p.odom_yaw_rate_bias_radps})
    if (!std::isfinite(v) || std::abs(v) > 1.0)
      return make_error(ErrorCode::kInvalidArgument, "sensor error " + std::to_string(v) + " outside [-1, 1]");
  return Status::Ok();
}

Expected<SensorStreams> simulate_sensor_streams(const Trajectory& trajectory, const SensorNoiseParams& params,
                                                TimeNs start_ns, const std::vector<TimeNs>& frame_times_ns,
                                                bool with_slam, std::uint64_t seed) {
  if (Status s = validate(params); !s.ok()) return s.error();
  const double duration_s = trajectory.duration_s();
  auto t_of = [&](TimeNs t_ns) { return ns_to_s(t_ns - start_ns); };
  SensorStreams out;

  // Yaw: truth + bias (random walk between samples) + white noise.
  {
    RandomStream rng(seed, RandomStreamId::kYawNoise);
    double bias = params.yaw_bias_initial_rad;
    const double dt = 1.0 / params.yaw_rate_hz;
    for (TimeNs t_ns : sample_times_ns(start_ns, duration_s, params.yaw_rate_hz)) {
      const double yaw = trajectory.pose_at(t_of(t_ns)).yaw_rad + bias + rng.normal(0.0, params.yaw_noise_sigma_rad);
      out.yaw.push_back(YawRow{t_ns, wrap_angle_rad(yaw), params.yaw_source});
      bias += rng.normal(0.0, params.yaw_bias_walk_rad_per_sqrt_s * std::sqrt(dt));
    }
  }

  // Odometry: the true twist with scale errors and a yaw-rate bias,
  // integrated as exact arcs from the identity (the odom frame is where
  // base_link was at the first sample, REP-105).
  {
    double x = 0.0, y = 0.0, yaw = 0.0;
    double t_s = 0.0;
    auto measured = [&](double at_s) {
      const Twist tw = trajectory.twist_at(at_s);
      return Twist{tw.v_mps * (1.0 + params.odom_speed_scale_error),
                   tw.w_radps * (1.0 + params.odom_yaw_rate_scale_error) + params.odom_yaw_rate_bias_radps};
    };
    for (TimeNs t_ns : sample_times_ns(start_ns, duration_s, params.odom_rate_hz)) {
      const double target_s = t_of(t_ns);
      while (t_s < target_s) {
        const double dt = std::min(kOdomIntegrationStepS, target_s - t_s);
        const Twist tw = measured(t_s + 0.5 * dt);
        const double dyaw = tw.w_radps * dt;
        const double mid = yaw + 0.5 * dyaw;
        // Midpoint rule on the heading: second-order, far below the drift modelled.
        x += tw.v_mps * dt * std::cos(mid);
        y += tw.v_mps * dt * std::sin(mid);
        yaw += dyaw;
        t_s += dt;
      }
      const Twist tw = measured(target_s);
      out.odom.push_back(OdomRow{t_ns, x, y, wrap_angle_rad(yaw), tw.v_mps, tw.w_radps});
    }
  }

  // Truth: at every odometry sample and every frame time, in time order.
  {
    std::vector<TimeNs> times = sample_times_ns(start_ns, duration_s, params.odom_rate_hz);
    times.insert(times.end(), frame_times_ns.begin(), frame_times_ns.end());
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    for (TimeNs t_ns : times) out.truth.push_back(pose_row(t_ns, trajectory.pose_at(t_of(t_ns))));
  }

  if (with_slam) {
    RandomStream rng(seed, RandomStreamId::kSlamNoise);
    for (TimeNs t_ns : sample_times_ns(start_ns, duration_s, params.slam_rate_hz)) {
      Pose2 p = trajectory.pose_at(t_of(t_ns));
      p.x_m += rng.normal(0.0, params.slam_position_sigma_m);
      p.y_m += rng.normal(0.0, params.slam_position_sigma_m);
      p.yaw_rad = wrap_angle_rad(p.yaw_rad + rng.normal(0.0, params.slam_yaw_sigma_rad));
      out.slam.push_back(pose_row(t_ns, p));
    }
  }
  return out;
}

}  // namespace vlp::sim
