#pragma once
// Separating LEDs that share a frequency: frequencies may be reused by LEDs
// far apart (recording-format.md), so the detections of one spectral peak
// are split by where they were placed. Single-linkage clustering on the
// horizontal plane: two placements closer than link_distance_m are one LED.
// Placement scatter is centimetres and reused LEDs are metres apart (a
// camera view), so the link distance sits comfortably between the two.
// Pure function.

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/expected.h"

namespace vlp::calibration {

inline constexpr std::size_t kMaxClusterPoints = 10'000'000;

// Per point, its cluster's index; clusters are numbered by decreasing size
// (ties: by the smallest member index), so the biggest is 0. Errors: a
// non-finite point, a non-positive link distance, too many points.
Expected<std::vector<int>> cluster_by_distance(std::span<const Eigen::Vector2d> points_m, double link_distance_m);

}  // namespace vlp::calibration
