#pragma once
// The rigid transform (rotation and translation, no scale) that best maps
// one set of corresponding points onto another in the least-squares sense
// (Kabsch / Umeyama without scale). A surveyed map lives in the SLAM's map
// frame, a reference map in the building's: before comparing LED positions
// the two frames are aligned this way. Pure functions.

#include <span>

#include <Eigen/Core>

#include "core/expected.h"

namespace vlp::calibration {

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation_m; }
};

enum class AlignmentKind {
  kPlanar,  // rotation about z only (both frames share gravity): >= 2 points
  kSpatial, // any rotation: >= 3 points not on one line
};

// Minimises sum |T(from[i]) - to[i]|^2. Errors: sizes differ, too few points,
// non-finite values, or a degenerate configuration (all points on one spot,
// or on one line for kSpatial).
Expected<RigidTransform> fit_rigid_transform(std::span<const Eigen::Vector3d> from,
                                             std::span<const Eigen::Vector3d> to, AlignmentKind kind);

}  // namespace vlp::calibration
