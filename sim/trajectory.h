#pragma once
// The robot's true motion: base_link in the map frame as a function of time,
// built from driving commands (hold, turn in place, drive to a point, arcs at
// speed) with smooth raised-cosine speed changes, and integrated exactly as
// piecewise-constant twists on a fine time step. Every consumer (renderer
// row by row, odometry, truth) evaluates the same function, so the streams
// agree with the images to rounding.

#include <cstddef>
#include <vector>

#include "core/expected.h"
#include "core/pose.h"

namespace vlp::sim {

// Sanity limits for commanded motion; the scenarios stay well inside them
// (0.8 m/s, 1 rad/s).
inline constexpr double kMaxSpeedMps = 3.0;
inline constexpr double kMaxTurnRateRadps = 4.0;
// Trajectories longer than this are refused before allocating (at the
// integration step below: 1.8 million states, about 70 MB).
inline constexpr double kMaxTrajectoryDurationS = 3600.0;

struct Twist {
  double v_mps = 0.0;     // forward speed
  double w_radps = 0.0;   // yaw rate
};

class Trajectory {
 public:
  // Integration step: at 0.8 m/s on a 0.8 m radius the pose is exact at
  // the steps and within a micrometre between them.
  static constexpr double kStepS = 0.002;

  // t_s from the start of the trajectory; clamped to [0, duration_s()].
  Pose2 pose_at(double t_s) const;
  Twist twist_at(double t_s) const;
  double duration_s() const { return static_cast<double>(twists_.size()) * kStepS; }

 private:
  friend class TrajectoryBuilder;
  struct State {
    double x_m, y_m, yaw_rad;  // yaw unwrapped
  };
  double z_m_ = 0.0;
  std::vector<State> states_;  // at t = k * kStepS, one more than twists_
  std::vector<Twist> twists_;  // held over [k, k+1) * kStepS
};

// Appends commands; the first invalid one is remembered and returned by
// build(), so scenario code reads as a list of moves.
class TrajectoryBuilder {
 public:
  explicit TrajectoryBuilder(const Pose2& start);

  // Stand still (speed must be zero) for duration_s.
  TrajectoryBuilder& hold(double duration_s);
  // Rotate on the spot by angle_rad (either sign), peak rate max_rate_radps.
  TrajectoryBuilder& turn_by(double angle_rad, double max_rate_radps);
  // Rotate on the spot to the map-frame yaw, the shorter way.
  TrajectoryBuilder& turn_to(double yaw_rad, double max_rate_radps);
  // Turn to face (x, y), drive there in a straight line at up to
  // max_speed_mps starting and ending at rest.
  TrajectoryBuilder& drive_to(double x_m, double y_m, double max_speed_mps, double max_rate_radps);
  // Change the forward speed smoothly over duration_s, driving straight.
  TrajectoryBuilder& change_speed(double target_mps, double duration_s);
  // At the current (non-zero) speed: a straight line, or an arc turning by
  // angle_rad (positive: left) on radius_m, the yaw rate eased in and out.
  TrajectoryBuilder& straight(double distance_m);
  TrajectoryBuilder& arc(double angle_rad, double radius_m);

  double time_s() const { return static_cast<double>(traj_.twists_.size()) * Trajectory::kStepS; }
  Pose2 pose() const;
  double speed_mps() const { return speed_mps_; }

  Expected<Trajectory> build() const;

 private:
  void push(const Twist& twist);
  bool fail_if(bool condition, const std::string& message);
  // A raised-cosine pulse of `rate` (ramp up ramp_s, hold, ramp down ramp_s)
  // integrating to `amount`; calls emit(rate_at_step) for each step.
  template <typename Emit>
  void pulse(double amount, double max_rate, double ramp_s, Emit emit);

  Trajectory traj_;
  double speed_mps_ = 0.0;
  Status status_;
};

}  // namespace vlp::sim
