#pragma once
// Where in the map frame an LED seen in one frame hangs: the geometry that
// turns one detection (distorted disc centre and size) plus the robot's
// pose at the exposure instant into a point on the ceiling.
//
// Two ways to get the depth along the viewing ray:
//  - the ceiling height is known: intersect the ray with the plane z = h;
//  - the LED diameter is known: the disc's apparent size gives the depth
//    (the inverse of predicted_diameter_px in core/solver_common.h), and so
//    the LED's height as well.
// Pure functions, safe to call concurrently.

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/pose.h"

namespace vlp::calibration {

// A viewing ray flatter than this (its vertical component over its length)
// meets the ceiling too far away, too obliquely to place anything.
inline constexpr double kMinRayElevationSine = 0.1;

// The line of sight through one pixel, in the map frame.
struct ViewRay {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // camera centre
  // Direction of the camera-frame ray (x/z, y/z, 1) rotated into the map:
  // scaling it by the depth along the optical axis gives the point.
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  // (x/z, y/z, 1) in the camera frame: undistorted normalized coordinates.
  Eigen::Vector3d ray_cam = Eigen::Vector3d::UnitZ();
};

// The ray through distorted pixel (u_px, v_px) of a camera on `mount`,
// base_link at `base_link_in_map`.
ViewRay view_ray(const CameraModel& camera, const Mount& mount, const Pose2& base_link_in_map, double u_px,
                 double v_px);

// Where `ray` meets the horizontal plane z = height_m, and the depth along
// the optical axis there. kNoSolution when the plane is not above the camera
// or the ray is flatter than kMinRayElevationSine.
struct CeilingPoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double depth_m = 0.0;  // along the camera's optical axis
};
Expected<CeilingPoint> intersect_ceiling(const ViewRay& ray, double height_m);

// Depth along the optical axis of a horizontal, downward-facing disc of
// diameter_m that images to diameter_px at ray.ray_cam. kNoSolution when the
// disc is seen nearly edge-on or lies outside the lens model; kInvalidArgument
// for a non-positive size.
Expected<double> depth_from_disc_size(const CameraModel& camera, const Mount& mount, const ViewRay& ray,
                                      double diameter_px, double diameter_m);

// The converse: the diameter of a disc at depth_m that images to diameter_px.
Expected<double> disc_diameter_at_depth(const CameraModel& camera, const Mount& mount, const ViewRay& ray,
                                        double diameter_px, double depth_m);

// The point at depth_m along `ray`.
inline Eigen::Vector3d point_at_depth(const ViewRay& ray, double depth_m) {
  return ray.origin_m + depth_m * ray.direction;
}

}  // namespace vlp::calibration
