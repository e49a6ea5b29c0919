#include "calibration/rigid_alignment.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace vlp::calibration {
namespace {

// Points closer than this to their centroid carry no orientation.
constexpr double kMinSpreadM = 1e-9;

}  // namespace

Expected<RigidTransform> fit_rigid_transform(std::span<const Eigen::Vector3d> from,
                                             std::span<const Eigen::Vector3d> to, AlignmentKind kind) {
  if (from.size() != to.size()) {
    return make_error(ErrorCode::kInvalidArgument, "alignment of " + std::to_string(from.size()) + " points onto " +
                                                       std::to_string(to.size()));
  }
  const std::size_t needed = kind == AlignmentKind::kPlanar ? 2 : 3;
  if (from.size() < needed) {
    return make_error(ErrorCode::kNoSolution, "alignment needs at least " + std::to_string(needed) +
                                                  " matched points, got " + std::to_string(from.size()));
  }
  Eigen::Vector3d mean_from = Eigen::Vector3d::Zero(), mean_to = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (!from[i].allFinite() || !to[i].allFinite())
      return make_error(ErrorCode::kInvalidArgument, "alignment point " + std::to_string(i) + " is not finite");
    mean_from += from[i];
    mean_to += to[i];
  }
  const double n = static_cast<double>(from.size());
  mean_from /= n;
  mean_to /= n;

  RigidTransform t;
  if (kind == AlignmentKind::kPlanar) {
    // Closed form for a rotation about z: atan2 of the summed cross and dot
    // products of the centred horizontal coordinates.
    double cross = 0.0, dot = 0.0, spread = 0.0;
    for (std::size_t i = 0; i < from.size(); ++i) {
      const Eigen::Vector2d a = (from[i] - mean_from).head<2>(), b = (to[i] - mean_to).head<2>();
      cross += a.x() * b.y() - a.y() * b.x();
      dot += a.dot(b);
      spread += a.squaredNorm();
    }
    if (spread < kMinSpreadM * kMinSpreadM)
      return make_error(ErrorCode::kNoSolution, "alignment points all lie on one spot: no rotation follows");
    t.rotation = Eigen::AngleAxisd(std::atan2(cross, dot), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < from.size(); ++i) h += (from[i] - mean_from) * (to[i] - mean_to).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv[1] < kMinSpreadM * kMinSpreadM * sv[0] || sv[0] < kMinSpreadM * kMinSpreadM)
      return make_error(ErrorCode::kNoSolution, "alignment points lie on one line: the rotation about it is free");
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    // A reflection is not a rigid motion: flip the weakest axis instead.
    if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
    t.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  }
  t.translation_m = mean_to - t.rotation * mean_from;
  return t;
}

}  // namespace vlp::calibration
