#include "calibration/spatial_clusters.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <unordered_map>

namespace vlp::calibration {
namespace {

struct DisjointSets {
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::size_t{0}); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::size_t> parent;
};

std::uint64_t cell_key(std::int64_t cx, std::int64_t cy) {
  return (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffu);
}

}  // namespace

Expected<std::vector<int>> cluster_by_distance(std::span<const Eigen::Vector2d> points_m, double link_distance_m) {
  if (!(link_distance_m > 0.0) || !std::isfinite(link_distance_m)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "cluster link distance " + std::to_string(link_distance_m) + " m must be positive");
  }
  if (points_m.size() > kMaxClusterPoints) {
    return make_error(ErrorCode::kLimitExceeded, std::to_string(points_m.size()) + " points to cluster, more than " +
                                                     std::to_string(kMaxClusterPoints));
  }
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    if (!points_m[i].allFinite() || points_m[i].cwiseAbs().maxCoeff() > 1e9 * link_distance_m) {
      return make_error(ErrorCode::kInvalidArgument, "cluster point " + std::to_string(i) + " is not finite or too far out");
    }
  }
  // Grid of link-distance cells: a neighbour within the link distance is
  // in the same or one of the eight adjacent cells.
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  auto cell = [&](const Eigen::Vector2d& p) {
    return std::pair<std::int64_t, std::int64_t>{static_cast<std::int64_t>(std::floor(p.x() / link_distance_m)),
                                                 static_cast<std::int64_t>(std::floor(p.y() / link_distance_m))};
  };
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const auto [cx, cy] = cell(points_m[i]);
    grid[cell_key(cx, cy)].push_back(i);
  }
  DisjointSets sets(points_m.size());
  const double link_sq = link_distance_m * link_distance_m;
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const auto [cx, cy] = cell(points_m[i]);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find(cell_key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (std::size_t j : it->second) {
          if (j > i && (points_m[i] - points_m[j]).squaredNorm() <= link_sq) sets.join(i, j);
        }
      }
    }
  }
  // Number clusters by decreasing size, ties by smallest member (the root,
  // since roots are the smallest index of their set).
  std::vector<std::size_t> size(points_m.size(), 0);
  for (std::size_t i = 0; i < points_m.size(); ++i) ++size[sets.find(i)];
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < points_m.size(); ++i)
    if (sets.find(i) == i) roots.push_back(i);
  std::stable_sort(roots.begin(), roots.end(), [&](std::size_t a, std::size_t b) { return size[a] > size[b]; });
  std::vector<int> label_of_root(points_m.size(), -1);
  for (std::size_t k = 0; k < roots.size(); ++k) label_of_root[roots[k]] = static_cast<int>(k);
  std::vector<int> labels(points_m.size());
  for (std::size_t i = 0; i < points_m.size(); ++i) labels[i] = label_of_root[sets.find(i)];
  return labels;
}

}  // namespace vlp::calibration
