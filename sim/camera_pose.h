#pragma once
// Where the camera is, in the map frame, for a base_link pose and a mount,
// and the image extent of a light seen from there.

#include <optional>

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/pose.h"
#include "sim/light_source.h"

namespace vlp::sim {

// The camera frame in the map frame: p_map = rotation * p_cam + translation_m.
struct CameraPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
};

// map <- base_link (planar pose, yaw about +z) <- camera (the mount).
CameraPose camera_pose_in_map(const Pose2& base_in_map, const Mount& mount);

// Axis-aligned box in distorted pixel coordinates (pixel centres are integers).
struct PixelExtent {
  double min_u_px = 0.0;
  double min_v_px = 0.0;
  double max_u_px = 0.0;
  double max_v_px = 0.0;

  void include(const PixelExtent& other);
};

// The bounding box of the light's outline as imaged, unclipped by the sensor;
// nullopt if the light is behind the camera. Points far outside the field of
// view are placed by the pinhole model so that a distortion polynomial
// folding back at large angles cannot pull them into the image.
std::optional<PixelExtent> light_image_extent(const CameraModel& camera, const CameraPose& pose,
                                              const LightSource& light);

// The extent lies inside the sensor with margin_px to spare on every side.
bool fully_in_view(const CameraModel& camera, const PixelExtent& extent, double margin_px);

}  // namespace vlp::sim
