#pragma once
// Summary statistics of a set of errors, as the accuracy tables print them.

#include <cstddef>
#include <span>

namespace vlp::evaluation {

struct ErrorStats {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p90 = 0.0;
  double max = 0.0;
};

// Percentiles by linear interpolation between order statistics (the
// "linear" method of numpy.percentile). Non-finite values are ignored. An
// empty input gives count 0 and zeros.
ErrorStats summarize(std::span<const double> values);

// The q-th percentile (0..100) of `values` as above; 0 for an empty input.
double percentile(std::span<const double> values, double q);

}  // namespace vlp::evaluation
