#pragma once
// One value from many noisy measurements of it, such that a minority of
// gross outliers (motion blur, partial discs, a mis-decoded frequency)
// cannot pull it: a weighted geometric median as the start, then Tukey's
// biweight by iteratively reweighted least squares, its scale first from the
// median residual and then from the RMS of the points inside the cut-off
// (a heavy minority of outliers inflates a median). Works on points of 1, 2
// or 3 dimensions (unused coordinates zero). Pure functions.

#include <cstddef>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/expected.h"

namespace vlp::calibration {

inline constexpr std::size_t kMaxMergePoints = 10'000'000;

struct WeightedPoint {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  double weight = 1.0;  // prior weight (> 0): confidence / variance
};

struct RobustMergeConfig {
  int dimensions = 2;  // 1, 2 or 3: how many leading coordinates count
  // Tukey cut-off in robust sigmas: a residual beyond it has zero weight.
  // 4.685 is the classic 95%-efficiency constant for one dimension; on a
  // radial distance the same value keeps > 99.9% of a 2D Gaussian.
  double cutoff_sigmas = 4.685;
  // The robust sigma is never taken below this (identical measurements
  // would otherwise make every other one an outlier).
  double min_sigma = 1e-4;
  int max_iterations = 50;
  double convergence = 1e-7;  // step size that ends the iteration
};

struct RobustMerge {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  // Per input: residual distance from `value` and whether it is an inlier
  // (inside the cut-off at the end).
  std::vector<double> residuals;
  std::vector<bool> inliers;
  std::size_t inlier_count = 0;
  // Robust sigma per coordinate (from the inliers' residuals).
  double sigma = 0.0;
  // Prior-weighted RMS residual distance of the inliers: how far a typical
  // measurement lies from the merged value.
  double spread = 0.0;
  int iterations = 0;
};

// Errors: no points, more than kMaxMergePoints, a non-finite value, a
// weight that is not positive, dimensions outside 1..3.
Expected<RobustMerge> robust_merge(std::span<const WeightedPoint> points, const RobustMergeConfig& config = {});

// Convenience for scalars (frequency, height, diameter): values[i] with
// weights[i]. Same errors; sizes must match.
Expected<RobustMerge> robust_merge_scalar(std::span<const double> values, std::span<const double> weights,
                                          const RobustMergeConfig& config);

}  // namespace vlp::calibration
