#include "calibration/robust_merge.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace vlp::calibration {
namespace {

TEST(RobustMerge, OutliersDoNotPullThePosition) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  const Eigen::Vector3d truth(2.0, -1.0, 0.0);
  std::vector<WeightedPoint> pts;
  for (int i = 0; i < 100; ++i) pts.push_back({truth + Eigen::Vector3d(noise(rng), noise(rng), 0.0), 1.0});
  // 20% gross outliers on one side (a blurred pass), with high weights.
  for (int i = 0; i < 25; ++i) pts.push_back({truth + Eigen::Vector3d(0.4 + noise(rng), 0.1, 0.0), 3.0});

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double w = 0;
  for (const auto& p : pts) mean += p.weight * p.value, w += p.weight;
  mean /= w;
  ASSERT_GT((mean - truth).norm(), 0.1);  // a weighted mean would be 18 cm off

  auto m = robust_merge(pts);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_LT((m->value - truth).norm(), 0.004);
  EXPECT_NEAR(m->sigma, 0.01, 0.003);
  for (std::size_t i = 100; i < pts.size(); ++i) EXPECT_FALSE(m->inliers[i]) << i;
  EXPECT_GE(m->inlier_count, 97u);
  EXPECT_LE(m->inlier_count, 100u);
  EXPECT_NEAR(m->spread, 0.01 * std::sqrt(2.0), 0.004);  // RMS distance of a 2D Gaussian
}

TEST(RobustMerge, WeightsCount) {
  // Two clean groups of equal size: the heavier one wins, the other is cut.
  std::vector<WeightedPoint> pts;
  for (int i = 0; i < 10; ++i) pts.push_back({Eigen::Vector3d(0.0, 0.001 * i, 0.0), 10.0});
  for (int i = 0; i < 10; ++i) pts.push_back({Eigen::Vector3d(1.0, 0.001 * i, 0.0), 1.0});
  auto m = robust_merge(pts);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->value.x(), 0.0, 1e-6);
  EXPECT_EQ(m->inlier_count, 10u);
}

TEST(RobustMerge, ScalarsAndThreeDimensions) {
  const std::vector<double> f = {1000.1, 999.9, 1000.0, 1000.2, 999.8, 1250.0};
  const std::vector<double> w(f.size(), 1.0);
  RobustMergeConfig c;
  c.min_sigma = 0.01;
  auto m = robust_merge_scalar(f, w, c);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->value.x(), 1000.0, 1e-6);
  EXPECT_FALSE(m->inliers.back());

  std::vector<WeightedPoint> pts = {{Eigen::Vector3d(1, 2, 3), 1.0}, {Eigen::Vector3d(1, 2, 3.002), 1.0},
                                    {Eigen::Vector3d(1, 2, 2.998), 1.0}, {Eigen::Vector3d(1, 2, 4), 1.0}};
  RobustMergeConfig c3;
  c3.dimensions = 3;
  auto m3 = robust_merge(pts, c3);
  ASSERT_TRUE(m3.ok());
  EXPECT_NEAR(m3->value.z(), 3.0, 1e-6);
  // dimensions = 2 ignores z entirely.
  auto m2 = robust_merge(pts);
  ASSERT_TRUE(m2.ok());
  EXPECT_EQ(m2->value.z(), 0.0);
}

TEST(RobustMerge, IdenticalPointsAreAllInliers) {
  std::vector<WeightedPoint> pts(5, WeightedPoint{Eigen::Vector3d(0.5, 0.5, 0.0), 1.0});
  auto m = robust_merge(pts);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->inlier_count, 5u);
  EXPECT_NEAR(m->value.x(), 0.5, 1e-12);
}

TEST(RobustMerge, RefusesBadInput) {
  EXPECT_FALSE(robust_merge({}).ok());
  std::vector<WeightedPoint> pts = {{Eigen::Vector3d::Zero(), 1.0}, {Eigen::Vector3d::Zero(), 0.0}};
  auto m = robust_merge(pts);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("point 1"), std::string::npos);
  RobustMergeConfig c;
  c.dimensions = 4;
  EXPECT_FALSE(robust_merge(std::vector<WeightedPoint>(1), c).ok());
  EXPECT_FALSE(robust_merge_scalar(std::vector<double>{1.0}, std::vector<double>{}, c).ok());
}

}  // namespace
}  // namespace vlp::calibration
