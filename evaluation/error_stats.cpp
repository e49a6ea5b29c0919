#include "evaluation/error_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vlp::evaluation {
namespace {

std::vector<double> sorted_finite(std::span<const double> values) {
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  std::sort(v.begin(), v.end());
  return v;
}

double percentile_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const double rank = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double frac = rank - static_cast<double>(lo);
  return v[lo] + frac * (v[hi] - v[lo]);
}

}  // namespace

double percentile(std::span<const double> values, double q) { return percentile_sorted(sorted_finite(values), q); }

ErrorStats summarize(std::span<const double> values) {
  const std::vector<double> v = sorted_finite(values);
  ErrorStats s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.median = percentile_sorted(v, 50.0);
  s.p90 = percentile_sorted(v, 90.0);
  s.max = v.back();
  return s;
}

}  // namespace vlp::evaluation
