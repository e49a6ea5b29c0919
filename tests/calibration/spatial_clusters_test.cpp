#include "calibration/spatial_clusters.h"

#include <vector>

#include <gtest/gtest.h>

namespace vlp::calibration {
namespace {

TEST(SpatialClusters, SplitsDistantGroupsBiggestFirst) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 5; ++i) p.emplace_back(0.01 * i, 0.0);         // small group at the origin
  for (int i = 0; i < 8; ++i) p.emplace_back(6.0, 3.0 + 0.02 * i);  // bigger group 6.7 m away
  auto labels = cluster_by_distance(p, 0.75);
  ASSERT_TRUE(labels.ok());
  for (int i = 0; i < 5; ++i) EXPECT_EQ((*labels)[static_cast<std::size_t>(i)], 1);
  for (int i = 5; i < 13; ++i) EXPECT_EQ((*labels)[static_cast<std::size_t>(i)], 0);
}

TEST(SpatialClusters, ChainsWithinTheLinkDistanceAcrossCells) {
  // Steps of 0.7 m across cell borders (including negative coordinates) stay one cluster.
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 6; ++i) p.emplace_back(-1.9 + 0.7 * i, -0.1);
  auto labels = cluster_by_distance(p, 0.75);
  ASSERT_TRUE(labels.ok());
  for (int l : *labels) EXPECT_EQ(l, 0);
  // ...and a gap of 0.8 m splits.
  p.emplace_back(p.back().x() + 0.8, -0.1);
  labels = cluster_by_distance(p, 0.75);
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ(labels->back(), 1);
}

TEST(SpatialClusters, RefusesBadInput) {
  std::vector<Eigen::Vector2d> p = {Eigen::Vector2d(0, 0), Eigen::Vector2d(std::nan(""), 0)};
  EXPECT_FALSE(cluster_by_distance(p, 0.5).ok());
  EXPECT_FALSE(cluster_by_distance({}, 0.0).ok());
  auto none = cluster_by_distance({}, 0.5);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace vlp::calibration
