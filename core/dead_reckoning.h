#pragma once
// Wheel odometry between VLP fixes (issue 2 item 8). Odometry poses live in
// the `odom` frame, which drifts but is continuous; a VLP fix anchors it to
// `map`. With the last fix F at t_fix, the pose at a later t is
//
//   pose(t) = F ∘ (odom(t_fix)^-1 ∘ odom(t))
//
// with odom(.) interpolated between samples (linear in x, y; shortest arc in
// yaw). The covariance is the fix's, propagated through that composition
// (first order), plus odometry noise that grows with the path driven and
// the rotation turned since the fix:
//
//   sigma_xy^2  += translation_sigma_per_sqrt_m^2 * distance_m     (each of x, y)
//   sigma_yaw^2 += rotation_sigma_per_sqrt_rad^2 * |rotation|_rad
//                + yaw_sigma_per_sqrt_m^2 * distance_m
//
// (random-walk errors: variance linear in distance, the usual wheel-odometry
// model). The defaults suit a small differential-drive robot on a hard floor.
//
// Thread safety: none. One instance per robot, fed in time order.

#include <cstddef>
#include <deque>
#include <optional>

#include "core/expected.h"
#include "core/pose.h"

namespace vlp {

// Odometry samples kept; the oldest are dropped first.
inline constexpr std::size_t kMaxOdomHistory = 8192;

// One wheel-odometry reading: base_link in the odom frame (z ignored).
struct OdomSample {
  TimeNs t_ns = 0;
  Pose2 pose_odom;
  double forward_speed_mps = 0.0;
  double yaw_rate_rad_per_s = 0.0;
};

struct DeadReckoningConfig {
  std::size_t max_history = kMaxOdomHistory;  // <= kMaxOdomHistory
  // Past the newest sample, poses are extrapolated with its speed and yaw
  // rate for at most this long (a frame may hold for a time slightly after
  // the last odometry reading); beyond it the query fails.
  TimeNs max_extrapolation_ns = 200'000'000;
  // Between two samples further apart than this the path is unknown (the
  // stream had a gap): a pose there is not interpolated but refused.
  TimeNs max_interpolation_gap_ns = 500'000'000;
  double translation_sigma_per_sqrt_m = 0.01;
  double rotation_sigma_per_sqrt_rad = 0.02;
  double yaw_sigma_per_sqrt_m = 0.005;
};

Status validate(const DeadReckoningConfig& config);

// A pose with its covariance (REP-103 order), as dead reckoning predicts it.
struct PoseEstimate {
  TimeNs t_ns = 0;
  Pose2 pose;
  Covariance6 covariance = Covariance6::Identity() * kUnobservedVariance;
  double distance_since_fix_m = 0.0;
  double rotation_since_fix_rad = 0.0;
};

class DeadReckoning {
 public:
  static Expected<DeadReckoning> create(const DeadReckoningConfig& config);

  // Rejects non-finite values and time stamps before the newest sample's; a
  // repeated time stamp replaces the sample.
  Status add(const OdomSample& sample);

  bool empty() const { return history_.empty(); }
  std::size_t size() const { return history_.size(); }
  std::optional<TimeNs> newest_t_ns() const;

  // base_link in odom at t_ns (interpolated, or extrapolated a little past
  // the newest sample). kNotFound outside the history or inside a gap.
  Expected<Pose2> odom_pose_at(TimeNs t_ns) const;

  // base_link at to_t_ns expressed in base_link at from_t_ns:
  // odom(from)^-1 ∘ odom(to). Either order of times is allowed.
  Expected<Pose2> relative_motion(TimeNs from_t_ns, TimeNs to_t_ns) const;

  // Anchors odometry to a VLP fix (pose in map at t_ns). Fails if the fix's
  // time is outside the odometry history.
  Status set_fix(const PoseEstimate& fix);
  bool has_fix() const { return fix_.has_value(); }
  std::optional<PoseEstimate> last_fix() const;

  // The fix carried forward to t_ns (t_ns may also precede the fix).
  Expected<PoseEstimate> predict(TimeNs t_ns) const;

 private:
  explicit DeadReckoning(const DeadReckoningConfig& config) : config_(config) {}

  struct Entry {
    OdomSample sample;
    double path_m = 0.0;     // cumulative distance driven since the first sample
    double turned_rad = 0.0;  // cumulative |rotation| since the first sample
  };
  struct Cumulative {
    Pose2 pose;
    double path_m = 0.0;
    double turned_rad = 0.0;
  };
  Expected<Cumulative> at(TimeNs t_ns) const;

  struct Anchor {
    PoseEstimate fix;
    Cumulative odom;  // odometry at the fix's time, kept so pruning cannot lose it
  };

  DeadReckoningConfig config_;
  std::deque<Entry> history_;  // strictly increasing t_ns
  std::optional<Anchor> fix_;
};

}  // namespace vlp
