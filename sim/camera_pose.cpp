#include "sim/camera_pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

namespace vlp::sim {
namespace {

// Outline points per light: enough that the polygon's box is within a
// fraction of a pixel of the true outline's box for lights up to a few
// hundred pixels (the margin added by the renderer covers the rest).
constexpr int kOutlinePoints = 48;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Beyond this normalized radius (about 72 degrees off axis, past any lens
// the project uses) the distortion polynomial is not trusted.
constexpr double kMaxTrustedNormalizedRadius = 3.0;

}  // namespace

CameraPose camera_pose_in_map(const Pose2& base_in_map, const Mount& mount) {
  const Eigen::Matrix3d r_map_base = Eigen::AngleAxisd(base_in_map.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CameraPose pose;
  pose.rotation = r_map_base * mount.rotation;
  pose.translation_m = Eigen::Vector3d(base_in_map.x_m, base_in_map.y_m, base_in_map.z_m) + r_map_base * mount.translation_m;
  return pose;
}

void PixelExtent::include(const PixelExtent& other) {
  min_u_px = std::min(min_u_px, other.min_u_px);
  min_v_px = std::min(min_v_px, other.min_v_px);
  max_u_px = std::max(max_u_px, other.max_u_px);
  max_v_px = std::max(max_v_px, other.max_v_px);
}

std::optional<PixelExtent> light_image_extent(const CameraModel& camera, const CameraPose& pose,
                                              const LightSource& light) {
  std::optional<PixelExtent> extent;
  const Eigen::Matrix3d map_to_cam = pose.rotation.transpose();
  for (int i = 0; i < kOutlinePoints; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kOutlinePoints;
    Eigen::Vector3d offset;
    if (light.shape == LightShape::kDisc) {
      offset = {0.5 * light.diameter_m * std::cos(a), 0.5 * light.diameter_m * std::sin(a), 0.0};
    } else {
      // Walk the rectangle's perimeter: the point where the ray at angle a
      // from the centre leaves the rectangle, plus its corners.
      const double half_l = 0.5 * light.length_m, half_w = 0.5 * light.width_m;
      const double c = std::cos(a), s = std::sin(a);
      const double t = std::min(std::abs(c) > 1e-12 ? half_l / std::abs(c) : kInf,
                                std::abs(s) > 1e-12 ? half_w / std::abs(s) : kInf);
      double lx = c * t, ly = s * t;
      if (i % 12 == 0) {  // the four corners, exactly
        const int corner = i / 12;
        lx = (corner == 0 || corner == 3) ? half_l : -half_l;
        ly = (corner < 2) ? half_w : -half_w;
      }
      const double cy = std::cos(light.yaw_rad), sy = std::sin(light.yaw_rad);
      offset = {cy * lx - sy * ly, sy * lx + cy * ly, 0.0};
    }
    const Eigen::Vector3d p_cam = map_to_cam * (light.centre_m + offset - pose.translation_m);
    if (p_cam.z() <= 1e-6) continue;
    const Eigen::Vector2d normalized(p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z());
    Eigen::Vector2d pixel;
    if (normalized.norm() < kMaxTrustedNormalizedRadius) {
      pixel = distort_to_pixel(camera, normalized);
    } else {
      pixel = {camera.fx_px * normalized.x() + camera.cx_px, camera.fy_px * normalized.y() + camera.cy_px};
    }
    const PixelExtent point{pixel.x(), pixel.y(), pixel.x(), pixel.y()};
    if (extent) {
      extent->include(point);
    } else {
      extent = point;
    }
  }
  return extent;
}

bool fully_in_view(const CameraModel& camera, const PixelExtent& extent, double margin_px) {
  return extent.min_u_px >= margin_px && extent.min_v_px >= margin_px &&
         extent.max_u_px <= camera.width_px - 1 - margin_px && extent.max_v_px <= camera.height_px - 1 - margin_px;
}

}  // namespace vlp::sim
