#include "core/single_led_solver.h"

#include <cmath>
#include <string>

#include <Eigen/Dense>

namespace vlp {
namespace {

// What the pose is a function of: the undistorted centre (normalized image
// coordinates, so that differentiating needs no further undistortion), the
// diameter, the yaw and the floor height.
enum Input { kX = 0, kY, kDiameter, kYaw, kFloorZ, kInputCount };
using InputVector = Eigen::Matrix<double, kInputCount, 1>;

// Central-difference steps per input: small against the sigmas that matter,
// large against rounding.
constexpr double kStepNormalized = 1e-7;
constexpr double kStepPx = 1e-4;
constexpr double kStepRad = 1e-7;
constexpr double kStepM = 1e-7;

std::string str(double v) { return std::to_string(v); }

struct DepthParts {
  Eigen::Vector3d ray;         // (x/z, y/z, 1) in the camera frame
  double from_diameter_m = 0;  // depth along the optical axis
  double from_floor_m = 0;
  double floor_slope = 0;      // d(height above the camera) / d(depth)
};

// Both depth candidates for one set of inputs. floor_used says whether the
// floor depth is computed.
Expected<DepthParts> depths(const InputVector& in, const LedObservation& o, const CameraModel& camera,
                            const Mount& mount, bool floor_used) {
  DepthParts p;
  p.ray << in[kX], in[kY], 1.0;
  const Eigen::Vector3d normal = disc_normal_in_camera(mount);
  const double view_cosine = std::abs(normal.dot(p.ray)) / p.ray.norm();
  if (view_cosine < kMinDiscViewCosine) {
    return make_error(ErrorCode::kNoSolution, "LED " + std::to_string(o.led.id) + " is seen nearly edge-on (cos " +
                                                  str(view_cosine) + "): no depth from its size");
  }
  // Inverting predicted_diameter_px: d = D sqrt(fx fy |det J| |n.r|) / Z.
  const double det = distortion_jacobian(camera, p.ray.head<2>()).determinant();
  if (!(det > 0.0)) {
    return make_error(ErrorCode::kNoSolution, "LED " + std::to_string(o.led.id) + " centre (" + str(o.u_px) +
                                                  ", " + str(o.v_px) + ") px lies outside the lens model");
  }
  p.from_diameter_m =
      o.led.diameter_m * std::sqrt(camera.fx_px * camera.fy_px * det * std::abs(normal.dot(p.ray))) / in[kDiameter];
  if (floor_used) {
    // The LED's height above the camera is (R_mount * Z * ray + t_mount).z
    // in base_link, whose z is the floor's plus any odometry climb.
    p.floor_slope = (mount.rotation * p.ray).z();
    const double height_m =
        o.led.position_m.z() - in[kFloorZ] - o.frame_to_observation.z_m - mount.translation_m.z();
    if (p.floor_slope <= 0.0 || height_m <= 0.0) {
      return make_error(ErrorCode::kNoSolution, "LED " + std::to_string(o.led.id) + " at z " +
                                                    str(o.led.position_m.z()) + " m is not above the camera (" +
                                                    str(height_m) + " m) on a floor at z " + str(in[kFloorZ]) +
                                                    " m");
    }
    p.from_floor_m = height_m / p.floor_slope;
  }
  return p;
}

// base_link at the frame's t_ns for the given inputs, the depths fused with a
// fixed weight on the diameter's (fixed so that the Jacobian propagates the
// measurements, not changes of the weighting).
Expected<Pose2> pose_from(const InputVector& in, const LedObservation& o, const CameraModel& camera,
                          const Mount& mount, bool floor_used, double diameter_weight) {
  auto parts = depths(in, o, camera, mount, floor_used);
  if (!parts) return parts.error();
  const double depth_m =
      diameter_weight * parts->from_diameter_m + (1.0 - diameter_weight) * (floor_used ? parts->from_floor_m : 0.0);
  const Eigen::Vector3d led_in_base = mount.rotation * (depth_m * parts->ray) + mount.translation_m;
  const double yaw = in[kYaw];
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d& led = o.led.position_m;
  const Pose2 at_observation{led.x() - (c * led_in_base.x() - s * led_in_base.y()),
                             led.y() - (s * led_in_base.x() + c * led_in_base.y()), led.z() - led_in_base.z(),
                             wrap_angle_rad(yaw)};
  return compose(at_observation, inverse(o.frame_to_observation));
}

Eigen::Vector4d as_vector(const Pose2& p) { return {p.x_m, p.y_m, p.z_m, p.yaw_rad}; }

}  // namespace

Expected<PoseFix> solve_single_led(const LedObservation& observation, const YawMeasurement& yaw,
                                   const CameraModel& camera, const Mount& mount,
                                   const SingleLedOptions& options) {
  if (Status s = validate(camera); !s.ok()) return s.error();
  if (Status s = validate(mount); !s.ok()) return s.error();
  if (Status s = validate(observation, camera); !s.ok()) return s.error();
  if (Status s = validate(yaw); !s.ok()) return s.error();
  if (options.floor) {
    if (Status s = validate(*options.floor); !s.ok()) return s.error();
  }
  if (!options.use_diameter && !options.floor) {
    return make_error(ErrorCode::kInvalidArgument, "single-LED solve without the diameter needs a flat floor");
  }
  const bool floor_used = options.floor.has_value();

  const Eigen::Vector2d centre_normalized =
      undistort_pixel(camera, Eigen::Vector2d(observation.u_px, observation.v_px));
  InputVector in;
  in << centre_normalized, observation.diameter_px, yaw.yaw_rad, floor_used ? options.floor->z_m : 0.0;

  auto parts = depths(in, observation, camera, mount, floor_used);
  if (!parts) return parts.error();

  // Inverse-variance fusion of the two depths. The diameter's depth varies
  // as Z * sigma_d / d; the floor's as sigma_floor / slope.
  double diameter_weight = 1.0;
  double chi_square = 0.0;
  int dof = 0;
  if (floor_used) {
    const double var_diameter = std::pow(parts->from_diameter_m * observation.diameter_sigma_px / in[kDiameter], 2);
    const double var_floor = std::pow(options.floor->sigma_m / parts->floor_slope, 2);
    if (options.use_diameter) {
      diameter_weight = var_floor / (var_diameter + var_floor);
      // Two depths of one quantity: their disagreement is a 1-dof test.
      chi_square = std::pow(parts->from_diameter_m - parts->from_floor_m, 2) / (var_diameter + var_floor);
      dof = 1;
    } else {
      diameter_weight = 0.0;
    }
  }

  auto pose = pose_from(in, observation, camera, mount, floor_used, diameter_weight);
  if (!pose) return pose.error();

  // Propagate the measurement sigmas through a central-difference Jacobian.
  // The centre enters through its undistortion, whose Jacobian is the
  // inverse of the lens's (implicit function theorem): no iterative inverse
  // has to be differentiated.
  const double steps[kInputCount] = {kStepNormalized, kStepNormalized, kStepPx, kStepRad, kStepM};
  Eigen::Matrix<double, 4, kInputCount> d_pose = Eigen::Matrix<double, 4, kInputCount>::Zero();
  for (int k = 0; k < kInputCount; ++k) {
    if (k == kFloorZ && !floor_used) continue;
    InputVector plus = in, minus = in;
    plus[k] += steps[k];
    minus[k] -= steps[k];
    auto p = pose_from(plus, observation, camera, mount, floor_used, diameter_weight);
    auto m = pose_from(minus, observation, camera, mount, floor_used, diameter_weight);
    if (!p || !m) return p ? m.error() : p.error();
    Eigen::Vector4d diff = as_vector(*p) - as_vector(*m);
    diff[3] = wrap_angle_rad(diff[3]);
    d_pose.col(k) = diff / (2.0 * steps[k]);
  }
  const Eigen::Matrix2d pixel_per_normalized =
      Eigen::Vector2d(camera.fx_px, camera.fy_px).asDiagonal() * distortion_jacobian(camera, centre_normalized);
  Eigen::Matrix<double, 4, kInputCount> jacobian = d_pose;
  jacobian.leftCols<2>() = d_pose.leftCols<2>() * pixel_per_normalized.inverse();
  InputVector sigma;
  sigma << observation.centre_sigma_px, observation.centre_sigma_px,
      options.use_diameter ? observation.diameter_sigma_px : 0.0, yaw.sigma_rad,
      floor_used ? options.floor->sigma_m : 0.0;
  const Eigen::Matrix4d covariance = jacobian * sigma.cwiseAbs2().asDiagonal() * jacobian.transpose();

  PoseFix fix;
  fix.pose = *pose;
  fix.covariance = covariance_from_xyz_yaw(covariance);
  fix.led_ids = {observation.led.id};
  fix.residual_rms_px = 0.0;
  fix.yaw_estimated = false;
  fix.iterations = 0;
  fix.chi_square = chi_square;
  fix.degrees_of_freedom = dof;
  return fix;
}

}  // namespace vlp
