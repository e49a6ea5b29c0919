#include "calibration/robust_merge.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace vlp::calibration {
namespace {

// Median of the distance from the centre of a standard Gaussian in 1, 2, 3
// dimensions (the chi distribution's median): divides a median residual
// into a per-coordinate sigma.
constexpr double kChiMedian[4] = {0.0, 0.6744897502, 1.1774100225, 1.5381722544};
constexpr int kWeiszfeldIterations = 100;

Eigen::Vector3d mask(const Eigen::Vector3d& v, int dims) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int i = 0; i < dims; ++i) out[i] = v[i];
  return out;
}

double weighted_median(std::vector<std::pair<double, double>> value_weight) {
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [v, w] : value_weight) total += w;
  double acc = 0.0;
  for (const auto& [v, w] : value_weight) {
    acc += w;
    if (acc >= 0.5 * total) return v;
  }
  return value_weight.back().first;
}

// Weighted geometric median (Weiszfeld, with the usual guard at a data point).
Eigen::Vector3d geometric_median(std::span<const WeightedPoint> pts, int dims, double eps) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  for (const auto& p : pts) {
    m += p.weight * mask(p.value, dims);
    wsum += p.weight;
  }
  m /= wsum;
  for (int it = 0; it < kWeiszfeldIterations; ++it) {
    Eigen::Vector3d num = Eigen::Vector3d::Zero();
    double den = 0.0;
    for (const auto& p : pts) {
      const double d = std::max((mask(p.value, dims) - m).norm(), eps);
      num += p.weight / d * mask(p.value, dims);
      den += p.weight / d;
    }
    const Eigen::Vector3d next = num / den;
    const double step = (next - m).norm();
    m = next;
    if (step < eps) break;
  }
  return m;
}

}  // namespace

Expected<RobustMerge> robust_merge(std::span<const WeightedPoint> points, const RobustMergeConfig& config) {
  const int dims = config.dimensions;
  if (dims < 1 || dims > 3) {
    return make_error(ErrorCode::kInvalidArgument, "robust merge dimensions " + std::to_string(dims) +
                                                       " outside 1..3");
  }
  if (points.empty()) return make_error(ErrorCode::kInvalidArgument, "robust merge of no points");
  if (points.size() > kMaxMergePoints) {
    return make_error(ErrorCode::kLimitExceeded, "robust merge of " + std::to_string(points.size()) +
                                                     " points, more than " + std::to_string(kMaxMergePoints));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].value.allFinite() || !std::isfinite(points[i].weight) || !(points[i].weight > 0.0)) {
      return make_error(ErrorCode::kInvalidArgument, "robust merge point " + std::to_string(i) +
                                                         " has a non-finite value or a weight " +
                                                         std::to_string(points[i].weight) + " that is not positive");
    }
  }
  if (!(config.min_sigma > 0.0) || !(config.cutoff_sigmas > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "robust merge min_sigma and cutoff_sigmas must be positive");
  }

  RobustMerge out;
  const std::size_t n = points.size();
  out.residuals.assign(n, 0.0);
  out.inliers.assign(n, true);
  Eigen::Vector3d m = geometric_median(points, dims, config.min_sigma * 1e-3);

  auto update_residuals = [&] {
    for (std::size_t i = 0; i < n; ++i) out.residuals[i] = (mask(points[i].value, dims) - m).norm();
  };
  auto robust_sigma = [&] {
    std::vector<std::pair<double, double>> rw;
    rw.reserve(n);
    for (std::size_t i = 0; i < n; ++i) rw.emplace_back(out.residuals[i], points[i].weight);
    return std::max(weighted_median(std::move(rw)) / kChiMedian[dims], config.min_sigma);
  };

  // Per-coordinate sigma from the RMS residual of the points inside a
  // cut-off: once gross outliers are beyond it, a better scale than the
  // median, which a heavy minority of outliers inflates.
  auto inlier_sigma = [&](double cutoff, double fallback) {
    double sq = 0.0, wsum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (out.residuals[i] >= cutoff) continue;
      sq += points[i].weight * out.residuals[i] * out.residuals[i];
      wsum += points[i].weight;
    }
    if (!(wsum > 0.0)) return fallback;
    return std::max(std::sqrt(sq / wsum / dims), config.min_sigma);
  };

  update_residuals();
  double sigma = robust_sigma();
  // Two rounds: the first from the median's scale, the second re-scaled
  // from the first's inliers (the start may sit between two groups).
  for (int round = 0; round < 2; ++round) {
    const double cutoff = config.cutoff_sigmas * sigma;
    for (int it = 0; it < config.max_iterations; ++it) {
      Eigen::Vector3d num = Eigen::Vector3d::Zero();
      double den = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double u = out.residuals[i] / cutoff;
        if (u >= 1.0) continue;
        const double w = points[i].weight * (1.0 - u * u) * (1.0 - u * u);
        num += w * mask(points[i].value, dims);
        den += w;
      }
      ++out.iterations;
      if (!(den > 0.0)) break;  // every point beyond the cut-off: keep the median
      const Eigen::Vector3d next = num / den;
      const double step = (next - m).norm();
      m = next;
      update_residuals();
      if (step < config.convergence) break;
    }
    sigma = inlier_sigma(cutoff, sigma);
  }

  const double cutoff = config.cutoff_sigmas * sigma;
  double sq = 0.0, wsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    out.inliers[i] = out.residuals[i] < cutoff;
    if (!out.inliers[i]) continue;
    ++out.inlier_count;
    sq += points[i].weight * out.residuals[i] * out.residuals[i];
    wsum += points[i].weight;
  }
  out.value = m;
  out.sigma = sigma;
  out.spread = wsum > 0.0 ? std::sqrt(sq / wsum) : 0.0;
  return out;
}

Expected<RobustMerge> robust_merge_scalar(std::span<const double> values, std::span<const double> weights,
                                          const RobustMergeConfig& config) {
  if (values.size() != weights.size()) {
    return make_error(ErrorCode::kInvalidArgument, "robust merge of " + std::to_string(values.size()) +
                                                       " values with " + std::to_string(weights.size()) + " weights");
  }
  std::vector<WeightedPoint> pts(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) pts[i] = WeightedPoint{Eigen::Vector3d(values[i], 0.0, 0.0), weights[i]};
  RobustMergeConfig c = config;
  c.dimensions = 1;
  return robust_merge(pts, c);
}

}  // namespace vlp::calibration
