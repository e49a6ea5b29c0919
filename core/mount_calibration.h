#pragma once
// Online self-calibration of the camera mount's tilt (roll about base_link x,
// pitch about base_link y) and of a disc-size scale, from the robot's own
// VLP fixes (issue 12 item 5).
//
// Why it is observable: a fix explains its LEDs' centres, their disc sizes,
// the flat floor and the yaw sensor with four pose unknowns (x, y, z, yaw).
// One LED gives five measurements (u, v, diameter, floor, yaw), so one
// number is left over: whether the LED's distance from its disc's size
// agrees with its distance from the heights along the ray. A tilted camera
// bends every ray the same way in base_link, so that disagreement grows with
// how far off-axis the LED is, along the tilt's direction; as the robot
// turns and the LED moves across the view, both tilt components are seen.
// Two or more LEDs in one frame give the tilt directly (their relative
// positions). The scale (1 + s) on every measured diameter takes up what
// shifts all distances alike (focal length, LED size, LED and floor
// heights), so that a common depth bias is not read as tilt.
//
// Estimator: each fix is linearised at its solution; the pose is
// marginalised out (Schur complement), leaving that fix's information about
// theta = (roll, pitch, s). The information and its vector are summed with
// exponential forgetting (a mount that was knocked is re-learnt), on top of
// a fixed prior that keeps the estimate at zero until fixes speak (so it is
// safe to apply from the first fix); the estimate is clamped to named bounds,
// and a fix whose residuals do not fit (chi-square gate) adds nothing.
//
// Pure: values in, values out. Thread safety: none (one per robot).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/solver_common.h"

namespace vlp {

// The tilt estimate never leaves +-this (a camera mounted worse is a fault
// to fix, not to calibrate away); the scale stays within +-kMaxDiameterScale.
inline constexpr double kMaxMountTiltRad = 3.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kMaxDiameterScale = 0.05;

struct MountCalibrationConfig {
  bool enabled = true;
  // Prior 1-sigma of each tilt angle and of the scale: how well a mount is
  // set up without calibration (0.3 deg, 1 % are a careful installation).
  double prior_tilt_sigma_rad = 0.5 * 3.14159265358979323846 / 180.0;
  double prior_scale_sigma = 0.01;
  // Each new fix multiplies the evidence so far by this: an effective memory
  // of 1 / (1 - forgetting) fixes.
  double forgetting = 0.999;
  // A fix whose whitened residuals' chi-square exceeds this is not used
  // (a misread LED, a moved light).
  double max_fix_chi_square = 30.0;
  // Evidence is taken only from fixes made while the robot stands still
  // (speed and turn rate at or under these). A moving rolling-shutter
  // camera stretches and shifts the disc along the motion, a bias that a
  // tilt and a scale would absorb: on a drive at 0.5 m/s with no tilt the
  // estimate learnt roll -0.27 deg, pitch +0.13 deg and took the mean from
  // 0.35 to 1.19 cm (vlp-eval moving-lowfreq). Robots stop often enough.
  double max_speed_mps = 0.05;
  double max_yaw_rate_rad_per_s = 0.05;
};

Status validate(const MountCalibrationConfig& config);

// The estimate: tilt to add to the configured mount, scale for diameters.
struct MountCorrection {
  double roll_rad = 0.0;   // about base_link x
  double pitch_rad = 0.0;  // about base_link y
  double diameter_scale = 0.0;  // measured diameters are divided by (1 + this)
  // 1-sigma of each, from the information gathered (the prior's when none).
  double roll_sigma_rad = 0.0;
  double pitch_sigma_rad = 0.0;
  double diameter_scale_sigma = 0.0;
  int fixes_used = 0;
};

// `mount` with the correction's tilt applied about base_link (the camera
// turns about its mounting point, so the translation stays).
Mount corrected_mount(const Mount& mount, const MountCorrection& correction);

// What one fix was solved from and what it found.
struct FixEvidence {
  std::vector<LedObservation> observations;  // diameters as measured (uncorrected)
  Pose2 pose;                                 // the fix, at the frame's t_ns
  std::optional<YawMeasurement> yaw;          // the yaw prior or measurement used, if any
  std::optional<FlatFloor> floor;
  bool use_diameter = true;
  // How fast the robot moved and turned at the fix (odometry, or the last
  // fix); nullopt when nothing tells, and then the fix is not used.
  std::optional<double> speed_mps;
  std::optional<double> yaw_rate_rad_per_s;
};

// The evidence gathered so far, to carry into a robot's next session.
struct MountCalibrationState {
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // symmetric, positive semi-definite
  Eigen::Vector3d information_vector = Eigen::Vector3d::Zero();
  int fixes_used = 0;
};

// Finite, symmetric, positive semi-definite information, fixes >= 0: a
// stored state that is not is refused rather than trusted.
Status validate(const MountCalibrationState& state);

class MountCalibration {
 public:
  static Expected<MountCalibration> create(const MountCalibrationConfig& config);

  // Adds the evidence of one fix, linearised at the current correction
  // (`mount` is the configured one, before the correction). Returns whether
  // the fix was used.
  bool add(const FixEvidence& fix, const CameraModel& camera, const Mount& mount);

  const MountCorrection& correction() const { return correction_; }

  MountCalibrationState state() const;
  // Continues from a saved state (validated first; refused, nothing changes).
  Status restore(const MountCalibrationState& state);

 private:
  explicit MountCalibration(const MountCalibrationConfig& config);
  void update_estimate();

  MountCalibrationConfig config_;
  Eigen::Matrix3d prior_information_;
  Eigen::Matrix3d information_ = Eigen::Matrix3d::Zero();  // of theta, from fixes
  Eigen::Vector3d information_vector_ = Eigen::Vector3d::Zero();
  MountCorrection correction_;
};

}  // namespace vlp
