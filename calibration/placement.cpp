#include "calibration/placement.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "core/solver_common.h"

namespace vlp::calibration {
namespace {

std::string str(double v) { return std::to_string(v); }

// Image diameter, in pixels, of a 1 m disc at depth 1 m along the ray: the
// disc's image scales as diameter_m / depth_m along a fixed ray.
Expected<double> pixels_per_metre_at_unit_depth(const CameraModel& camera, const Mount& mount, const ViewRay& ray) {
  const Eigen::Vector3d normal = disc_normal_in_camera(mount);
  const double view_cosine = std::abs(normal.dot(ray.ray_cam)) / ray.ray_cam.norm();
  if (view_cosine < kMinDiscViewCosine) {
    return make_error(ErrorCode::kNoSolution,
                      "disc seen nearly edge-on (cos " + str(view_cosine) + "): no depth from its size");
  }
  std::optional<double> d = predicted_diameter_px(camera, ray.ray_cam, normal, 1.0);
  if (!d || !(*d > 0.0)) {
    return make_error(ErrorCode::kNoSolution, "ray (" + str(ray.ray_cam.x()) + ", " + str(ray.ray_cam.y()) +
                                                  ") lies outside the lens model");
  }
  return *d;
}

}  // namespace

ViewRay view_ray(const CameraModel& camera, const Mount& mount, const Pose2& base_link_in_map, double u_px,
                 double v_px) {
  const Eigen::Vector2d normalized = undistort_pixel(camera, Eigen::Vector2d(u_px, v_px));
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(base_link_in_map.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d base(base_link_in_map.x_m, base_link_in_map.y_m, base_link_in_map.z_m);
  ViewRay ray;
  ray.ray_cam = Eigen::Vector3d(normalized.x(), normalized.y(), 1.0);
  ray.origin_m = base + yaw * mount.translation_m;
  ray.direction = yaw * mount.rotation * ray.ray_cam;
  return ray;
}

Expected<CeilingPoint> intersect_ceiling(const ViewRay& ray, double height_m) {
  const double rise_m = height_m - ray.origin_m.z();
  if (!std::isfinite(height_m) || !(rise_m > 0.0)) {
    return make_error(ErrorCode::kNoSolution, "ceiling height " + str(height_m) + " m is not above the camera at z " +
                                                  str(ray.origin_m.z()) + " m");
  }
  const double elevation = ray.direction.z() / ray.direction.norm();
  if (!(elevation >= kMinRayElevationSine)) {
    return make_error(ErrorCode::kNoSolution, "viewing ray too flat to meet the ceiling (elevation sine " +
                                                  str(elevation) + ")");
  }
  CeilingPoint p;
  p.depth_m = rise_m / ray.direction.z();
  p.position_m = point_at_depth(ray, p.depth_m);
  return p;
}

Expected<double> depth_from_disc_size(const CameraModel& camera, const Mount& mount, const ViewRay& ray,
                                      double diameter_px, double diameter_m) {
  if (!(diameter_px > 0.0) || !(diameter_m > 0.0) || !std::isfinite(diameter_px) || !std::isfinite(diameter_m)) {
    return make_error(ErrorCode::kInvalidArgument, "disc size " + str(diameter_px) + " px for a " + str(diameter_m) +
                                                       " m LED: both must be positive");
  }
  auto unit = pixels_per_metre_at_unit_depth(camera, mount, ray);
  if (!unit) return unit.error();
  return *unit * diameter_m / diameter_px;
}

Expected<double> disc_diameter_at_depth(const CameraModel& camera, const Mount& mount, const ViewRay& ray,
                                        double diameter_px, double depth_m) {
  if (!(diameter_px > 0.0) || !(depth_m > 0.0) || !std::isfinite(diameter_px) || !std::isfinite(depth_m)) {
    return make_error(ErrorCode::kInvalidArgument, "disc size " + str(diameter_px) + " px at depth " + str(depth_m) +
                                                       " m: both must be positive");
  }
  auto unit = pixels_per_metre_at_unit_depth(camera, mount, ray);
  if (!unit) return unit.error();
  return diameter_px * depth_m / *unit;
}

}  // namespace vlp::calibration
