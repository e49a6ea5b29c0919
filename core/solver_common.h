#pragma once
// Values shared by the single- and multi-LED solvers: what one identified
// LED in one frame tells them, what they answer, and the measurement model
// both use (where an LED appears and how large its disc looks).

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "core/pose.h"

namespace vlp {

// Limits on the sigmas a caller may hand in: a zero sigma would make a
// measurement infinitely certain and the normal equations singular.
inline constexpr double kMinSigmaPx = 1e-6;
inline constexpr double kMaxSigmaPx = 1e4;
inline constexpr double kMinYawSigmaRad = 1e-9;
inline constexpr double kMaxYawSigmaRad = 10.0;
inline constexpr double kMinFloorSigmaM = 1e-9;
inline constexpr double kMaxFloorSigmaM = 100.0;
// How far a disc centre may lie outside the sensor, in disc diameters: a
// centre further out belongs to a disc the decoder should have called cut off.
inline constexpr double kMaxCentreOutsideSensorDiameters = 1.0;
// A disc seen closer to edge-on than this (|cos| of the angle between the
// viewing ray and the disc normal) gives no usable depth from its size.
inline constexpr double kMinDiscViewCosine = 0.05;

// One identified LED in one frame.
struct LedObservation {
  Led led;  // from the map
  // Disc centre as imaged (distorted), in full-sensor-frame pixels.
  double u_px = 0.0;
  double v_px = 0.0;
  // Area-equivalent diameter of the disc's image, 2 * sqrt(area / pi), in
  // distorted pixels. See predicted_diameter_px for the model.
  double diameter_px = 0.0;
  double centre_sigma_px = 0.5;    // 1 sigma, each of u and v
  double diameter_sigma_px = 0.5;  // 1 sigma
  // Exposure instant of the LED's row relative to the frame's t_ns
  // (camera.row_mid_exposure_s(v_px)); carried for callers that look up yaw
  // or odometry at that instant. The solvers use frame_to_observation.
  TimeNs t_offset_ns = 0;
  // base_link at the frame's t_ns -> base_link at this observation's
  // exposure instant, from odometry; identity when the robot stands still.
  Pose2 frame_to_observation;
};

// A yaw measurement and its 1-sigma uncertainty.
struct YawMeasurement {
  double yaw_rad = 0.0;
  double sigma_rad = 0.0;
};

// The robot drives on a flat floor: base_link's height in the map frame is
// known to within sigma_m. Gives a second depth for each LED whose height
// the map holds.
struct FlatFloor {
  double z_m = 0.0;
  double sigma_m = 0.01;
};

// A solved pose.
struct PoseFix {
  Pose2 pose;  // base_link in map at the frame's t_ns
  // REP-103 order x y z roll pitch yaw; roll and pitch variances are
  // kUnobservedVariance, their cross terms zero.
  Covariance6 covariance = Covariance6::Identity() * kUnobservedVariance;
  std::vector<std::uint32_t> led_ids;
  // RMS over the LEDs of the distance between measured and reprojected
  // centres, px (0 for a single LED, whose centre is fitted exactly).
  double residual_rms_px = 0.0;
  // True when the yaw came from the LEDs (two or more), false when it is the
  // yaw measurement carried through.
  bool yaw_estimated = false;
  // Levenberg-Marquardt iterations; 0 for the closed-form single-LED solve.
  int iterations = 0;
  // Sum of squared whitened residuals and its degrees of freedom (residuals
  // minus unknowns), for gating with chi_square_tail_probability. A single
  // LED has one only when the floor and the disc size both give its depth.
  double chi_square = 0.0;
  int degrees_of_freedom = 0;

  double yaw_sigma_rad() const;
  // Standard deviation of the horizontal position along its worst axis.
  double horizontal_sigma_m() const;
};

// Checks one observation: finite values, positive diameter and sigmas within
// their limits, centre on (or near) the sensor, the LED's map entry sane.
Status validate(const LedObservation& observation, const CameraModel& camera);
Status validate(const YawMeasurement& yaw);
Status validate(const FlatFloor& floor);

// The disc's normal (map +z) in the camera frame. The disc is horizontal and
// yaw turns about the vertical, so only the mount's tilt matters.
Eigen::Vector3d disc_normal_in_camera(const Mount& mount);

// Area-equivalent diameter, in distorted pixels, of the image of a disc of
// diameter_m whose centre is at p_cam (camera frame) with unit normal
// normal_cam. To first order in the disc's angular size, the image of a small
// planar patch of area A has area fx * fy * |det J_dist| * A * |n . r| / Z^2,
// with r = p_cam / Z and J_dist the lens's distortion Jacobian. This is exact
// for an undistorted disc parallel to the image plane; nullopt if p_cam is
// behind the camera or outside the lens model.
std::optional<double> predicted_diameter_px(const CameraModel& camera, const Eigen::Vector3d& p_cam,
                                            const Eigen::Vector3d& normal_cam, double diameter_m);

// Where an LED appears to a camera on a robot at base_link_in_map: the LED's
// position in the camera frame, the distorted centre pixel and the predicted
// diameter. nullopt when the LED is behind the camera or outside the lens
// model. Tests and the simulator use this to build exact observations.
struct PredictedObservation {
  Eigen::Vector3d p_cam = Eigen::Vector3d::Zero();
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double diameter_px = 0.0;
};
std::optional<PredictedObservation> predict_observation(const CameraModel& camera, const Mount& mount,
                                                        const Pose2& base_link_in_map, const Led& led);

// Upper tail probability of a chi-square statistic with `dof` degrees of
// freedom (Wilson-Hilferty approximation, good to about 0.01 for dof >= 2;
// enough to gate associations). 1 when dof <= 0.
double chi_square_tail_probability(double chi_square, int dof);

// A 6x6 covariance from the 4x4 covariance of (x, y, z, yaw), with roll and
// pitch unobserved.
Covariance6 covariance_from_xyz_yaw(const Eigen::Matrix4d& covariance_xyz_yaw);

}  // namespace vlp
