#pragma once
// One robot's positioning path: decoded lights + yaw + wheel odometry in,
// positions out (issue 2 items 6-8). The server, vlp-replay and the demo
// all run this class; they differ only in how inputs reach it (issue 12).
//
//   frame (FrameLights, from decode_lights)
//     -> assembled when every earlier frame is answered: duplicates merged,
//        identified against the map near the last VLP fix (the hint, if it
//        is at most hint_max_age_ns old), exposure instants stamped
//     -> usable lights: modulated, identified, in the current map
//     -> yaw matched at the reference light's exposure instant (YawSynchronizer)
//     -> waits for odometry past the frame's rows, if the robot sends odometry
//     -> one LED: solve_single_led with that yaw; two or more: solve_multi_led
//        with the yaw as a prior (and the fix's yaw refines the yaw sensor's
//        bias estimate)
//     -> pose at the frame's t_ns; anchors dead reckoning
//   no usable light, no yaw, or no solution
//     -> the last fix carried forward with odometry (source odom), so the robot
//        always has a position once it has had one fix.
//
// Answers do not depend on arrival timing: a frame is assembled only once the
// frames before it are answered (so its hint is the same however inputs were
// batched), its yaw is decided by the samples alone (yaw_synchronizer.h), and
// it waits for odometry that brackets its rows (or for max_wait_ns of robot
// time) rather than extrapolating.
//
// Rolling shutter (item 6d): a light on sensor row v was exposed at
// t_ns + camera.row_mid_exposure_s(v); yaw and odometry motion are taken at
// that instant and the pose is reported at the frame's t_ns.
//
// Outputs come out in the order frames were added, as values, from
// take_outputs() and expire(now); the caller chooses "now" (a server timer or
// replay's merged clock), so the class holds no clock.
//
// Thread safety: none. One instance per robot, fed in time order from one
// strand or thread. set_map may swap the map between calls (hot reload).

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/camera_model.h"
#include "core/dead_reckoning.h"
#include "core/expected.h"
#include "core/frame_decoder.h"
#include "core/led_identifier.h"
#include "core/led_map.h"
#include "core/mount_calibration.h"
#include "core/pose.h"
#include "core/solver_common.h"
#include "core/yaw_synchronizer.h"

namespace vlp {

// Frames accepted but not yet answered (waiting for yaw, or behind one that is).
inline constexpr std::size_t kMaxPendingLocalizerFrames = kMaxPendingSyncFrames;
// The oldest last fix that may still narrow identification (the hint).
inline constexpr TimeNs kMaxHintAgeNs = 60'000'000'000;

enum class NoFixReason {
  kNoLed,         // no light of the system in view
  kUnknownLed,    // a modulated light whose frequency (or id) is not in the map
  kAmbiguous,     // a frequency that matches two LEDs, or one LED claimed twice
  kCutOff,        // the only lights are cut off by the crop or sensor edge
  kNoYaw,         // no yaw could be matched with the frame (yaw_synchronizer.h's rule)
  kSolverFailed,  // the solver found no pose
  kNoMap,         // no map has been set
};
const char* to_string(NoFixReason reason);

enum class FixSource { kVlp, kOdom };
const char* to_string(FixSource source);

struct NoFix {
  NoFixReason reason = NoFixReason::kNoLed;
  std::string message;
};

struct Fix {
  Pose2 pose;  // base_link in map at the output's t_ns
  Covariance6 covariance = Covariance6::Identity() * kUnobservedVariance;
  FixSource source = FixSource::kVlp;
  std::vector<std::uint32_t> led_ids;  // empty for odom
  // Time span the yaw was matched across (YawMatch::gap_ns); 0 for odom.
  TimeNs sync_gap_ns = 0;
  bool yaw_estimated = false;  // yaw solved from two or more LEDs
  // For odom: why this frame gave no VLP fix.
  std::optional<NoFix> vlp_miss;
};

struct LocalizerOutput {
  TimeNs t_ns = 0;    // the frame's t_ns
  FrameKey key = 0;   // returned by add_frame
  std::variant<Fix, NoFix> result;
  // The frame's lights as assembled (merged, identified, stamped), for
  // callers that report detections.
  FrameObservation observation;

  const Fix* fix() const { return std::get_if<Fix>(&result); }
  const NoFix* no_fix() const { return std::get_if<NoFix>(&result); }
};

struct YawBiasConfig {
  // Estimate sensor yaw - LED yaw from multi-LED fixes and subtract it from
  // the yaw given to the single-LED solver (issue item 6b: check and correct
  // the yaw sensor).
  bool enabled = true;
  // Exponential smoothing weight of each new multi-LED fix.
  double gain = 0.1;
  // Multi-LED fixes whose yaw sigma exceeds this do not count.
  double max_fix_yaw_sigma_rad = 0.01;
  // Fixes needed before the estimate is applied.
  int min_fixes = 3;
  // A disagreement larger than this is an outlier (a wrong fix), not bias.
  double max_bias_rad = 0.2;
};

// Identification near the robot's last VLP fix: LEDs farther than radius_m
// are not candidates, which separates frequencies reused across a building
// (map validation keeps those 6 m apart, core/led_map.h: a camera footprint
// of ~2 m plus 1 m of travel stays inside 3 m and clear of the twin). The
// defaults are the server's (ServerConfig::hint_radius_mm, hint_max_age_ms).
inline constexpr double kDefaultHintRadiusM = 3.0;
inline constexpr TimeNs kDefaultHintMaxAgeNs = 1'000'000'000;
struct HintConfig {
  double radius_m = kDefaultHintRadiusM;      // 0: no hint
  TimeNs max_age_ns = kDefaultHintMaxAgeNs;   // <= kMaxHintAgeNs; an older fix gives no hint
};

struct LocalizerConfig {
  CameraModel camera;
  Mount mount;
  LightAssemblyConfig assembly;
  HintConfig hint;
  SyncConfig sync;
  DeadReckoningConfig odometry;
  // base_link's height on a flat floor; nullopt: depth from disc size only.
  std::optional<FlatFloor> floor = FlatFloor{0.0, 0.01};
  bool use_diameter = true;
  YawBiasConfig yaw_bias;
  // Online estimate of the mount's tilt and a disc-size scale from the fixes
  // (core/mount_calibration.h), applied to the fixes that follow.
  MountCalibrationConfig mount_calibration;
  // Lights below this decoder confidence are not used for positioning.
  double min_confidence = 0.0;
  std::size_t max_pending = kMaxPendingLocalizerFrames;  // <= kMaxPendingLocalizerFrames
};

// Checks camera, mount, sync and odometry configs and the limits.
Status validate(const LocalizerConfig& config);

// What a robot's localizer has learnt about the robot itself (its mount and
// its yaw sensor), to carry into its next session: the server stores it per
// robot, so a reconnect or a server restart does not start from zero.
struct RobotLearning {
  MountCalibrationState mount;
  double yaw_bias_rad = 0.0;  // the running estimate (see YawBiasConfig)
  int yaw_bias_fixes = 0;     // multi-LED fixes it was averaged over
};

// A stored state that is not finite, in range and consistent is refused.
Status validate(const RobotLearning& learning);

class RobotLocalizer {
 public:
  static Expected<RobotLocalizer> create(const LocalizerConfig& config,
                                         std::shared_ptr<const LedMap> map = nullptr);

  // Swaps the map; frames already queued are solved with the new one.
  void set_map(std::shared_ptr<const LedMap> map);
  const std::shared_ptr<const LedMap>& map() const { return map_; }

  // Both reject non-finite values and time going backwards (kOutOfOrder).
  Status add_yaw(const YawSample& sample);
  Status add_odometry(const OdomSample& sample);

  // Queues a frame's lights as decode_lights found them; its output comes
  // from take_outputs()/expire(). Frames must come in non-decreasing t_ns;
  // more than kMaxCropsPerFrame * kMaxLightsPerCrop lights is kLimitExceeded.
  Expected<FrameKey> add_frame(FrameLights frame);

  // Outputs decided by the inputs so far, in frame order.
  std::vector<LocalizerOutput> take_outputs();
  // Also answers frames whose wait for yaw has run out by now_ns.
  std::vector<LocalizerOutput> expire(TimeNs now_ns);

  // sensor yaw - LED yaw, once min_fixes multi-LED fixes have been seen.
  std::optional<double> yaw_bias_rad() const;
  // What has been learnt so far, and a restart from what a previous session
  // of the robot learnt (refused, nothing changes, if it fails validate()).
  RobotLearning learning() const;
  Status restore(const RobotLearning& learning);

  // The mount self-calibration so far (zero until fixes tell otherwise).
  const MountCorrection& mount_correction() const { return mount_calibration_.correction(); }
  std::optional<PoseEstimate> last_vlp_fix() const { return last_vlp_fix_; }
  // The hint a frame at frame_t_ns would be identified with now.
  std::optional<PositionHint> hint_for(TimeNs frame_t_ns) const;
  std::size_t pending() const { return pending_.size(); }
  const LocalizerConfig& config() const { return config_; }

 private:
  RobotLocalizer(const LocalizerConfig& config, YawSynchronizer sync, DeadReckoning odometry,
                 MountCalibration mount_calibration, std::shared_ptr<const LedMap> map);

  struct Pending {
    FrameKey key = 0;
    FrameLights lights;           // until assembled
    FrameObservation frame;       // once assembled
    bool assembled = false;
    bool needs_yaw = false;
    std::optional<SyncResult> sync;
    // Odometry must reach this instant (the frame's last usable row) before
    // the frame is solved, unless the wait ran out.
    TimeNs odometry_needed_t_ns = 0;
    bool odometry_waited_out = false;
  };

  void assemble(Pending& frame);
  TimeNs readout_ns() const;  // row 0's start to the last row's end of exposure
  void absorb(std::vector<SyncResult> results);
  bool ready(const Pending& frame) const;
  std::vector<LocalizerOutput> drain(std::optional<TimeNs> now_ns);
  LocalizerOutput solve(Pending& frame);
  std::variant<Fix, NoFix> solve_vlp(const Pending& frame);
  std::variant<Fix, NoFix> carry_forward(const Pending& frame, NoFix why);
  // How fast the robot moved and turned about t_ns (odometry over a short
  // window; without odometry the step from the last fix, its translation and
  // rotation): what tells the mount self-calibration whether it stood still.
  struct Motion {
    std::optional<double> speed_mps;
    std::optional<double> yaw_rate_rad_per_s;
  };
  Motion motion_at(TimeNs t_ns, const Pose2& pose) const;
  Pose2 frame_to(TimeNs frame_t_ns, TimeNs t_ns, double yaw_rate_rad_per_s) const;
  void update_yaw_bias(double sensor_yaw_rad, const PoseFix& fix);

  LocalizerConfig config_;
  YawSynchronizer sync_;
  DeadReckoning odometry_;
  MountCalibration mount_calibration_;
  std::shared_ptr<const LedMap> map_;
  std::deque<Pending> pending_;
  FrameKey next_key_ = 0;
  std::vector<LocalizerOutput> early_;  // answered by add_frame's overflow, not yet taken
  std::optional<TimeNs> last_frame_t_ns_;
  std::optional<PoseEstimate> last_vlp_fix_;
  double yaw_bias_rad_ = 0.0;
  int yaw_bias_fixes_ = 0;
};

}  // namespace vlp
