#include "core/tone_curve.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace vlp {
namespace {

constexpr double kFullScale = 255.0;

// A row and the light half a period later, between two rows (indices into
// the profile).
struct Pair {
  int a = 0;
  int b0 = 0;
  double frac = 0.0;  // where between b0 and b0 + 1
};

// The profile's rows as fractions of full scale (unusable rows too, never
// paired), their logarithms and the pairs.
struct PairedRows {
  std::vector<double> value;
  std::vector<double> log_value;
  std::vector<Pair> pairs;
};

// The half-period sums' residual about their straight line over the
// spread of the light, for the rows' light `light`.
double misfit(const PairedRows& rows, const std::vector<double>& light) {
  const auto n = static_cast<double>(rows.pairs.size());
  double st = 0.0, stt = 0.0, ss = 0.0, sts = 0.0, sss = 0.0, sl = 0.0, sll = 0.0;
  for (const Pair& p : rows.pairs) {
    const double a = light[static_cast<std::size_t>(p.a)];
    const double b = (1.0 - p.frac) * light[static_cast<std::size_t>(p.b0)] + p.frac * light[static_cast<std::size_t>(p.b0) + 1];
    const double s = a + b, t = p.a;
    st += t;
    stt += t * t;
    ss += s;
    sts += t * s;
    sss += s * s;
    sl += a;
    sll += a * a;
  }
  const double var_t = stt - st * st / n;
  const double cov = sts - st * ss / n;
  const double var_s = sss - ss * ss / n;
  const double residual = var_t > 0.0 ? var_s - cov * cov / var_t : var_s;
  const double spread = sll - sl * sl / n;
  return spread > 0.0 ? std::max(residual, 0.0) / spread : 0.0;
}

double misfit_at(const PairedRows& rows, double gamma, std::vector<double>& light) {
  for (std::size_t i = 0; i < rows.value.size(); ++i) light[i] = std::exp(gamma * rows.log_value[i]);
  return misfit(rows, light);
}

}  // namespace

ToneCurve::ToneCurve(double gamma) : gamma_(gamma) {
  for (int v = 0; v < 256; ++v)
    table_[static_cast<std::size_t>(v)] = gamma == 1.0 ? v : kFullScale * std::pow(v / kFullScale, gamma);
}

double ToneCurve::at(double value) const {
  const double v = std::clamp(value, 0.0, kFullScale);
  const auto i = static_cast<std::size_t>(std::min(std::floor(v), kFullScale - 1.0));
  const double f = v - static_cast<double>(i);
  return (1.0 - f) * table_[i] + f * table_[i + 1];
}

Expected<ToneEstimate> estimate_tone_gamma(const RowProfile& profile, double period_rows,
                                           const ToneEstimateOptions& options) {
  if (!(period_rows > 0.0) || !std::isfinite(period_rows) || profile.value.size() != profile.weight.size()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "tone estimate: period " + std::to_string(period_rows) + " rows or profile sizes invalid");
  }
  const int n = static_cast<int>(profile.value.size());
  const double half = 0.5 * period_rows;
  auto usable = [&](int i) {
    return i >= 0 && i < n && profile.weight[static_cast<std::size_t>(i)] > 0.0 &&
           profile.value[static_cast<std::size_t>(i)] < options.saturation_level;
  };
  PairedRows rows;
  rows.value.resize(static_cast<std::size_t>(n));
  rows.log_value.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    rows.value[static_cast<std::size_t>(i)] = std::max(profile.value[static_cast<std::size_t>(i)], 0.5) / kFullScale;
  double lo = kFullScale, hi = 0.0;
  for (int i = 0; i < n; ++i) {
    const double j = i + half;
    const int j0 = static_cast<int>(std::floor(j));
    if (!usable(i) || !usable(j0) || !usable(j0 + 1)) continue;
    const double v = profile.value[static_cast<std::size_t>(i)];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    rows.pairs.push_back(Pair{i, j0, j - j0});
  }
  if (static_cast<int>(rows.pairs.size()) < options.min_pairs || hi - lo < options.min_swing) {
    return make_error(ErrorCode::kNoSolution, "tone estimate: " + std::to_string(rows.pairs.size()) +
                                                  " unclipped row pairs half a period apart, swing " +
                                                  std::to_string(hi - lo) + ": too little to see a curve");
  }

  ToneEstimate est;
  est.pairs = static_cast<int>(rows.pairs.size());
  est.linear_misfit = misfit(rows, rows.value);
  // A linear output is the common case: when gamma 1 beats its neighbours
  // 1 -+ 1/8 the search is not needed, and v^(1 -+ 1/8) = v / v^(1/8),
  // v * v^(1/8) costs three square roots, no logarithm.
  std::vector<double> below(rows.value.size()), above(rows.value.size());
  for (std::size_t i = 0; i < rows.value.size(); ++i) {
    const double eighth = std::sqrt(std::sqrt(std::sqrt(rows.value[i])));
    below[i] = rows.value[i] / eighth;
    above[i] = rows.value[i] * eighth;
  }
  if (est.linear_misfit <= misfit(rows, below) && est.linear_misfit <= misfit(rows, above)) {
    est.misfit = est.linear_misfit;
    return est;
  }
  for (int i = 0; i < n; ++i)
    rows.log_value[static_cast<std::size_t>(i)] = usable(i) ? std::log(rows.value[static_cast<std::size_t>(i)]) : 0.0;
  // Golden-section search: the misfit has one minimum over the range.
  constexpr double kInvPhi = 0.6180339887498949;
  constexpr double kGammaTolerance = 0.005;
  double a = kMinToneGamma, b = kMaxToneGamma;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  std::vector<double>& light = below;  // reused
  double fc = misfit_at(rows, c, light), fd = misfit_at(rows, d, light);
  while (b - a > kGammaTolerance) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - kInvPhi * (b - a);
      fc = misfit_at(rows, c, light);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + kInvPhi * (b - a);
      fd = misfit_at(rows, d, light);
    }
  }
  est.gamma = 0.5 * (a + b);
  est.misfit = misfit_at(rows, est.gamma, light);
  return est;
}

}  // namespace vlp
