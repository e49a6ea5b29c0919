#include "core/stripe_period.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "core/pixel_kernels.h"

namespace vlp {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kBaselineTerms = 3;  // 1, tau, tau^2
constexpr int kMaxParams = kBaselineTerms + 2 * kMaxStripeHarmonics + 1;
using ParamMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxParams, kMaxParams>;
using ParamVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;

// The valid rows, centred so that phase and frequency decorrelate.
struct Samples {
  std::vector<double> t;    // row - centre
  std::vector<double> tau;  // t / half span, for the baseline
  std::vector<double> y;
  std::vector<double> w;
  std::vector<int> index;   // position in the full profile (for lags)
  int span = 0;             // full profile length covered
};

Samples valid_samples(const RowProfile& profile) {
  Samples s;
  int first = -1, last = -1;
  for (int i = 0; i < static_cast<int>(profile.value.size()); ++i) {
    if (profile.weight[static_cast<std::size_t>(i)] > 0.0) {
      if (first < 0) first = i;
      last = i;
    }
  }
  if (first < 0) return s;
  s.span = last - first + 1;
  const double centre = 0.5 * (first + last);
  const double half = std::max(0.5 * (last - first), 1.0);
  // Sized once: grown row by row, the five vectors cost ~45 allocations a
  // crop on the server's hot path.
  const auto rows = static_cast<std::size_t>(s.span);
  s.t.reserve(rows);
  s.tau.reserve(rows);
  s.y.reserve(rows);
  s.w.reserve(rows);
  s.index.reserve(rows);
  for (int i = first; i <= last; ++i) {
    const double w = profile.weight[static_cast<std::size_t>(i)];
    if (w <= 0.0) continue;
    s.t.push_back(i - centre);
    s.tau.push_back((i - centre) / half);
    s.y.push_back(profile.value[static_cast<std::size_t>(i)]);
    s.w.push_back(w);
    s.index.push_back(i - first);
  }
  return s;
}

// cos and sin of 2 pi f t for increasing t: a rotation per one-row step
// (profiles are mostly contiguous), a direct evaluation across gaps.
class Phasor {
 public:
  explicit Phasor(double f)
      : f_(f), step_c_(std::cos(kTwoPi * f)), step_s_(std::sin(kTwoPi * f)) {}
  void at(double t, double* c, double* s) {
    if (started_ && t == last_t_ + 1.0) {
      const double next_c = c_ * step_c_ - s_ * step_s_;
      s_ = s_ * step_c_ + c_ * step_s_;
      c_ = next_c;
    } else {
      c_ = std::cos(kTwoPi * f_ * t);
      s_ = std::sin(kTwoPi * f_ * t);
      started_ = true;
    }
    last_t_ = t;
    *c = c_;
    *s = s_;
  }

 private:
  double f_, step_c_, step_s_;
  double c_ = 1.0, s_ = 0.0, last_t_ = 0.0;
  bool started_ = false;
};

// Weighted residual of the quadratic baseline, and its weighted sum of squares.
std::vector<double> detrend(const Samples& s, double* baseline_ss) {
  // The normal equations of (1, tau, tau^2) need only the weighted moments
  // of tau up to the fourth.
  double m0 = 0.0, m1 = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0, b0 = 0.0, b1 = 0.0, b2 = 0.0;
  for (std::size_t i = 0; i < s.y.size(); ++i) {
    const double w = s.w[i], t = s.tau[i], t2 = t * t, wy = w * s.y[i];
    m0 += w;
    m1 += w * t;
    m2 += w * t2;
    m3 += w * t2 * t;
    m4 += w * t2 * t2;
    b0 += wy;
    b1 += wy * t;
    b2 += wy * t2;
  }
  Eigen::Matrix3d ata;
  ata << m0, m1, m2, m1, m2, m3, m2, m3, m4;
  const Eigen::Vector3d atb(b0, b1, b2);
  const Eigen::Vector3d coef = ata.ldlt().solve(atb);
  std::vector<double> e(s.y.size());
  *baseline_ss = 0.0;
  for (std::size_t i = 0; i < s.y.size(); ++i) {
    e[i] = s.y[i] - (coef(0) + coef(1) * s.tau[i] + coef(2) * s.tau[i] * s.tau[i]);
    *baseline_ss += s.w[i] * e[i] * e[i];
  }
  return e;
}

// Coarse period in rows from the normalised autocorrelation of the
// detrended profile: the first local maximum past the first negative lobe
// that reaches most of the highest one (a square wave's autocorrelation
// peaks about equally at P, 2P, ...). 0 when there is none.
double coarse_period(const Samples& s, const std::vector<double>& e, double min_period,
                     int max_lag) {
  std::vector<double> dense(static_cast<std::size_t>(s.span), 0.0);
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(s.span), 0);
  for (std::size_t i = 0; i < e.size(); ++i) {
    dense[static_cast<std::size_t>(s.index[i])] = e[i];
    valid[static_cast<std::size_t>(s.index[i])] = 1;
  }
  // Energies of the two overlapping parts from prefix sums of squares, so
  // that each lag costs one multiply-add per row.
  std::vector<double> prefix_sq(static_cast<std::size_t>(s.span) + 1, 0.0);
  for (int i = 0; i < s.span; ++i) {
    const double a = dense[static_cast<std::size_t>(i)];
    prefix_sq[static_cast<std::size_t>(i) + 1] = prefix_sq[static_cast<std::size_t>(i)] + a * a;
  }
  const double total_sq = prefix_sq.back();
  std::vector<double> ac(static_cast<std::size_t>(max_lag + 2), 0.0);
  for (int lag = 1; lag <= max_lag + 1 && lag < s.span; ++lag) {
    const double* a = dense.data();
    const double* b = dense.data() + lag;
    const int overlap = s.span - lag;
    // Four partial sums: one would wait on each addition's latency.
    double partial[4] = {0.0, 0.0, 0.0, 0.0};
    int i = 0;
    for (; i + 4 <= overlap; i += 4) {
      for (int q = 0; q < 4; ++q) partial[q] += a[i + q] * b[i + q];
    }
    for (; i < overlap; ++i) partial[0] += a[i] * b[i];
    const double xy = (partial[0] + partial[1]) + (partial[2] + partial[3]);
    const double xx = prefix_sq[static_cast<std::size_t>(overlap)];
    const double yy = total_sq - prefix_sq[static_cast<std::size_t>(lag)];
    ac[static_cast<std::size_t>(lag)] = (xx > 0.0 && yy > 0.0) ? xy / std::sqrt(xx * yy) : 0.0;
  }
  int start = 1;
  while (start <= max_lag && ac[static_cast<std::size_t>(start)] > 0.0) ++start;
  if (start > max_lag) return 0.0;
  const int min_lag = std::max(start, static_cast<int>(std::floor(min_period)));
  double best = 0.0;
  for (int lag = min_lag; lag <= max_lag; ++lag) {
    const double v = ac[static_cast<std::size_t>(lag)];
    if (v > ac[static_cast<std::size_t>(lag - 1)] && v >= ac[static_cast<std::size_t>(lag + 1)]) {
      best = std::max(best, v);
    }
  }
  if (best <= 0.0) return 0.0;
  constexpr double kHarmonicPeakRatio = 0.8;
  for (int lag = min_lag; lag <= max_lag; ++lag) {
    const double v = ac[static_cast<std::size_t>(lag)];
    const double before = ac[static_cast<std::size_t>(lag - 1)];
    const double after = ac[static_cast<std::size_t>(lag + 1)];
    if (v > before && v >= after && v >= kHarmonicPeakRatio * best) {
      const double curvature = before - 2.0 * v + after;
      const double shift = curvature < 0.0 ? 0.5 * (before - after) / curvature : 0.0;
      return lag + std::clamp(shift, -0.5, 0.5);
    }
  }
  return 0.0;
}

// The stripes' edges: where the profile crosses half-way between its dark
// and bright levels (10th and 90th percentiles), each crossing counted
// once the profile has gone a fifth of the swing past the half-way level
// (so noise on a plateau is no edge). A 50 %-duty wave crosses every half
// period whatever its phase, exposure or tone curve (bright and dark runs
// alternate, so a pair of them is a period), and a disc spanning 1.5
// periods always shows three crossings; a baseline or a harmonic cannot
// move them, which makes them the check on a fit over few periods.
struct Transitions {
  int count = 0;
  double first_t = 0.0;
  double last_t = 0.0;
  double before_last_t = 0.0;
  // Twice the mean spacing over an even number of runs (as many bright as
  // dark ones, so that a tone curve's longer bright runs do not bias it);
  // 0 with fewer than three crossings.
  double period_rows() const {
    if (count < 3) return 0.0;
    const int runs = count % 2 == 1 ? count - 1 : count - 2;
    return 2.0 * ((count % 2 == 1 ? last_t : before_last_t) - first_t) / runs;
  }
};

Transitions find_transitions(const Samples& s) {
  Transitions out;
  const std::size_t n = s.y.size();
  if (n < 4) return out;
  std::vector<double> sorted = s.y;
  const auto at = [&](double q) {
    const auto k = static_cast<std::ptrdiff_t>(std::lround(q * static_cast<double>(n - 1)));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    return sorted[static_cast<std::size_t>(k)];
  };
  const double lo = at(0.1), hi = at(0.9);
  if (!(hi > lo)) return out;
  const double mid = 0.5 * (lo + hi);
  constexpr double kHysteresisFraction = 0.2;
  const double band = kHysteresisFraction * (hi - lo);
  int side = 0;  // +1 above the half-way level, -1 below, 0 not yet known
  for (std::size_t i = 0; i < n; ++i) {
    const double v = s.y[i] - mid;
    const int now = v > band ? 1 : (v < -band ? -1 : 0);
    if (now == 0 || now == side) continue;
    if (side != 0) {
      // The last sample still on the old side, and the crossing after it.
      std::size_t j = i - 1;
      while (j > 0 && (s.y[j] - mid) * side <= 0.0) --j;
      const double a = s.y[j] - mid, b = s.y[j + 1] - mid;
      const double t = s.t[j] + (s.t[j + 1] - s.t[j]) * (a == b ? 0.5 : a / (a - b));
      if (out.count == 0) out.first_t = t;
      out.before_last_t = out.last_t;
      out.last_t = t;
      ++out.count;
    }
    side = now;
  }
  return out;
}

// Energy of the best weighted sinusoid at `f` cycles/row in the detrended
// profile (a weighted periodogram), via a rotation recurrence.
double sinusoid_energy(const Samples& s, const std::vector<double>& e, double f) {
  double scc = 0.0, sss = 0.0, scs = 0.0, sec = 0.0, ses = 0.0;
  Phasor phasor(f);
  for (std::size_t i = 0; i < e.size(); ++i) {
    double c = 0.0, sn = 0.0;
    phasor.at(s.t[i], &c, &sn);
    const double w = s.w[i];
    scc += w * c * c;
    sss += w * sn * sn;
    scs += w * c * sn;
    sec += w * e[i] * c;
    ses += w * e[i] * sn;
  }
  const double det = scc * sss - scs * scs;
  if (det <= 0.0) return 0.0;
  const double b = (sss * sec - scs * ses) / det;
  const double c = (scc * ses - scs * sec) / det;
  return b * sec + c * ses;
}

// Fills one row of the model's design: baseline, harmonics, d/df.
void design_row(double t, double tau, double c1, double s1, int harmonics, const double* p,
                double* row) {
  row[0] = 1.0;
  row[1] = tau;
  row[2] = tau * tau;
  double ck = c1, sk = s1, dfreq = 0.0;
  for (int k = 1; k <= harmonics; ++k) {
    const int at = kBaselineTerms + 2 * (k - 1);
    row[at] = ck;
    row[at + 1] = sk;
    dfreq += kTwoPi * k * t * (-p[at] * sk + p[at + 1] * ck);
    const double next_c = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = next_c;
  }
  row[kBaselineTerms + 2 * harmonics] = dfreq;
}

// Two doubles in one SSE2 / NEON register (GCC/Clang vector extensions).
typedef double Double2 __attribute__((vector_size(16)));

// J^T W J (lower triangle), J^T W r and the weighted residual sum of squares
// of the model with H harmonics at frequency f; `used` columns (the linear
// ones only, or all with d/df). The decoder's hottest loop: fixed sizes, only
// the lower triangle of the symmetric matrix (packed row by row), and two
// profile rows per step, one in each lane, which halves the instructions of
// the scalar loop (Eigen's per-row rank update was measured slower).
template <int H>
void accumulate_normal_equations(const Samples& s, double f, int linear, int used, const double* p,
                                 double (&jtj)[kMaxParams][kMaxParams], double (&jtr)[kMaxParams],
                                 double* ss) {
  constexpr int kParams = kBaselineTerms + 2 * H + 1;
  constexpr int kPacked = kParams * (kParams + 1) / 2;
  Double2 m[kPacked] = {};
  Double2 v[kParams] = {};
  Double2 sum_sq = {};
  double rows[2][kParams];
  Double2 lanes[kParams];
  Phasor phasor(f);
  const std::size_t n = s.y.size();
  for (std::size_t u = 0; u < n; u += 2) {
    double w[2] = {0.0, 0.0}, r[2] = {0.0, 0.0};
    for (std::size_t lane = 0; lane < 2; ++lane) {
      double* row = rows[lane];
      if (u + lane >= n) {  // odd count: the last step's second lane weighs nothing
        std::fill(row, row + kParams, 0.0);
        continue;
      }
      const std::size_t i = u + lane;
      double c1 = 0.0, s1 = 0.0;
      phasor.at(s.t[i], &c1, &s1);
      design_row(s.t[i], s.tau[i], c1, s1, H, p, row);
      if (used < kParams) row[kParams - 1] = 0.0;
      double model = 0.0;
      for (int a = 0; a < linear; ++a) model += row[a] * p[a];
      w[lane] = s.w[i];
      r[lane] = s.y[i] - model;
    }
    const Double2 wv = {w[0], w[1]};
    const Double2 rv = {r[0], r[1]};
    for (int a = 0; a < kParams; ++a) lanes[a] = Double2{rows[0][a], rows[1][a]};
    // Unrolled completely (the bounds are constants): the packed index is
    // then a constant too and the triangle a straight run of multiply-adds.
#pragma GCC unroll 16
    for (int a = 0; a < kParams; ++a) {
      const Double2 wa = wv * lanes[a];
      v[a] += wa * rv;
#pragma GCC unroll 16
      for (int b = 0; b <= a; ++b) m[a * (a + 1) / 2 + b] += wa * lanes[b];
    }
    sum_sq += wv * rv * rv;
  }
  int k = 0;
  for (int a = 0; a < kParams; ++a) {
    if (a < used) jtr[a] = v[a][0] + v[a][1];
    for (int b = 0; b <= a; ++b, ++k) {
      if (a < used) jtj[a][b] = m[k][0] + m[k][1];
    }
  }
  *ss = sum_sq[0] + sum_sq[1];
}

// cos and sin of 2 pi k / kDepthSamples, for sampling one period of the fit.
constexpr int kDepthSamples = 64;
struct DepthTable {
  double cos[kDepthSamples];
  double sin[kDepthSamples];
};
const DepthTable& depth_table() {
  static const DepthTable table = [] {
    DepthTable t{};
    for (int k = 0; k < kDepthSamples; ++k) {
      t.cos[k] = std::cos(kTwoPi * k / kDepthSamples);
      t.sin[k] = std::sin(kTwoPi * k / kDepthSamples);
    }
    return t;
  }();
  return table;
}

}  // namespace

RowProfile chord_row_profile(const GrayImageView& image, double cx_px, double cy_px,
                             double radius_px, double inner_margin_px) {
  RowProfile profile;
  if (image.empty() || !(radius_px > inner_margin_px) || !std::isfinite(cx_px) ||
      !std::isfinite(cy_px)) {
    return profile;
  }
  const double inner = radius_px - inner_margin_px;
  const int y0 = std::max(0, static_cast<int>(std::ceil(cy_px - inner)));
  const int y1 = std::min(image.height_px - 1, static_cast<int>(std::floor(cy_px + inner)));
  if (y1 < y0) return profile;
  profile.row_offset = y0;
  profile.value.assign(static_cast<std::size_t>(y1 - y0 + 1), 0.0);
  profile.weight.assign(static_cast<std::size_t>(y1 - y0 + 1), 0.0);
  for (int y = y0; y <= y1; ++y) {
    const double dy = y - cy_px;
    const double half = std::sqrt(std::max(inner * inner - dy * dy, 0.0));
    const int x0 = std::max(0, static_cast<int>(std::ceil(cx_px - half)));
    const int x1 = std::min(image.width_px - 1, static_cast<int>(std::floor(cx_px + half)));
    if (x1 < x0) continue;
    const std::uint8_t* row = image.row(y);
    const int n = x1 - x0 + 1;
    const std::uint32_t sum = pixel::row_sum(row + x0, n);
    profile.value[static_cast<std::size_t>(y - y0)] = static_cast<double>(sum) / n;
    profile.weight[static_cast<std::size_t>(y - y0)] = n;
  }
  return profile;
}

Expected<PeriodEstimate> estimate_period(const RowProfile& profile, const PeriodConfig& config) {
  if (profile.value.size() != profile.weight.size()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "row profile has " + std::to_string(profile.value.size()) + " values but " +
                          std::to_string(profile.weight.size()) + " weights");
  }
  if (profile.value.size() > static_cast<std::size_t>(kMaxProfileRows)) {
    return make_error(ErrorCode::kLimitExceeded, "row profile of " +
                                                     std::to_string(profile.value.size()) +
                                                     " rows exceeds " + std::to_string(kMaxProfileRows));
  }
  for (std::size_t i = 0; i < profile.value.size(); ++i) {
    if (!std::isfinite(profile.value[i]) || !std::isfinite(profile.weight[i]) ||
        profile.weight[i] < 0.0) {
      return make_error(ErrorCode::kInvalidArgument,
                        "row profile sample " + std::to_string(i) + " is not finite or has a negative weight");
    }
  }
  if (!(config.min_period_rows >= kMinStripePeriodRows) || !(config.min_periods >= 1.0) ||
      config.max_harmonics < 1 || config.max_harmonics > kMaxStripeHarmonics ||
      config.max_iterations < 1) {
    return make_error(ErrorCode::kInvalidArgument, "period config out of range (min_period_rows " +
                                                       std::to_string(config.min_period_rows) +
                                                       ", max_harmonics " +
                                                       std::to_string(config.max_harmonics) + ")");
  }

  const Samples s = valid_samples(profile);
  const int n = static_cast<int>(s.y.size());
  const int max_lag = static_cast<int>(std::floor(s.span / config.min_periods));
  constexpr int kMinRows = 8;
  if (n < kMinRows || max_lag < static_cast<int>(std::ceil(config.min_period_rows)) + 1) {
    return make_error(ErrorCode::kNoSolution,
                      "row profile has " + std::to_string(n) + " usable rows over a span of " +
                          std::to_string(s.span) + ": too few for a period");
  }

  PeriodEstimate est;
  est.rows_used = n;
  double baseline_ss = 0.0;
  const std::vector<double> e = detrend(s, &baseline_ss);
  double mean_level = 0.0, weight_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    mean_level += s.w[static_cast<std::size_t>(i)] * s.y[static_cast<std::size_t>(i)];
    weight_sum += s.w[static_cast<std::size_t>(i)];
  }
  mean_level /= weight_sum;
  if (baseline_ss <= 0.0) return est;  // perfectly flat: no stripes

  const Transitions transitions = find_transitions(s);
  est.transitions = transitions.count;
  est.transition_period_rows = transitions.period_rows();
  double p0 = coarse_period(s, e, config.min_period_rows, max_lag);
  // Over two periods or less the detrended profile's autocorrelation is
  // pulled by the baseline (a quadratic takes up much of 1.5 periods) and
  // may peak at a harmonic; the crossings are not.
  const bool crossings_disagree = est.transition_period_rows > 0.0 &&
                                  !(std::abs(p0 / est.transition_period_rows - 1.0) <= kMaxTransitionMismatch);
  if (crossings_disagree && est.transition_period_rows >= config.min_period_rows &&
      est.transition_period_rows <= max_lag) {
    p0 = est.transition_period_rows;
  }
  if (p0 <= 0.0) return est;

  // Refine on the periodogram within +-0.75 row (or 8 %, for the long
  // periods a crossing estimate may start from) of the coarse period, on a
  // grid finer than the peak's width (1 / span), then a parabola.
  const double window = std::max(0.75, 0.08 * p0);
  const double f_lo = 1.0 / (p0 + window), f_hi = 1.0 / std::max(p0 - window, config.min_period_rows);
  const double step = 1.0 / (4.0 * s.span);
  const int grid = std::clamp(static_cast<int>(std::ceil((f_hi - f_lo) / step)), 2, 256);
  const double df = (f_hi - f_lo) / grid;
  int best_k = 0;
  double best_e = -1.0;
  std::vector<double> energy(static_cast<std::size_t>(grid + 1));
  for (int k = 0; k <= grid; ++k) {
    energy[static_cast<std::size_t>(k)] = sinusoid_energy(s, e, f_lo + k * df);
    if (energy[static_cast<std::size_t>(k)] > best_e) {
      best_e = energy[static_cast<std::size_t>(k)];
      best_k = k;
    }
  }
  double f = f_lo + best_k * df;
  if (best_k > 0 && best_k < grid) {
    const double a = energy[static_cast<std::size_t>(best_k - 1)];
    const double b = energy[static_cast<std::size_t>(best_k)];
    const double c = energy[static_cast<std::size_t>(best_k + 1)];
    const double curvature = a - 2.0 * b + c;
    if (curvature < 0.0) f += std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5) * df;
  }

  // Harmonics below Nyquist only (with a margin: at Nyquist the sine
  // column vanishes).
  constexpr double kMaxHarmonicCyclesPerRow = 0.45;
  const int harmonics =
      std::clamp(static_cast<int>(std::floor(kMaxHarmonicCyclesPerRow / f)), 1, config.max_harmonics);
  const int linear = kBaselineTerms + 2 * harmonics;
  const int params = linear + 1;
  if (n <= params) return est;

  // Linear parameters at the refined frequency, then Gauss-Newton on all.
  // Normal equations accumulated by hand: at most kMaxParams unknowns and a
  // few hundred rows, where a general matrix product costs more than it does.
  double p[kMaxParams] = {};
  double jtj[kMaxParams][kMaxParams];
  double jtr[kMaxParams];
  auto accumulate = [&](int used, double* ss) {
    switch (harmonics) {
      case 1: accumulate_normal_equations<1>(s, f, linear, used, p, jtj, jtr, ss); break;
      case 2: accumulate_normal_equations<2>(s, f, linear, used, p, jtj, jtr, ss); break;
      case 3: accumulate_normal_equations<3>(s, f, linear, used, p, jtj, jtr, ss); break;
      default: accumulate_normal_equations<4>(s, f, linear, used, p, jtj, jtr, ss); break;
    }
  };
  auto solve = [&](int used, ParamVector* x) {
    ParamMatrix m(used, used);
    ParamVector rhs(used);
    for (int a = 0; a < used; ++a) {
      rhs(a) = jtr[a];
      for (int b = 0; b <= a; ++b) m(a, b) = m(b, a) = jtj[a][b];
    }
    const Eigen::LDLT<ParamMatrix> ldlt(m);
    if (ldlt.info() != Eigen::Success) return false;
    *x = ldlt.solve(rhs);
    return x->allFinite();
  };
  double ss = 0.0;
  ParamVector delta;
  accumulate(linear, &ss);
  if (!solve(linear, &delta)) return est;
  for (int a = 0; a < linear; ++a) p[a] = delta(a);
  bool converged = false;
  for (int iter = 0; iter < config.max_iterations && !converged; ++iter) {
    accumulate(params, &ss);
    if (!solve(params, &delta)) break;
    for (int a = 0; a < linear; ++a) p[a] += delta(a);
    // Never let one step leave the periodogram peak it started on.
    f += std::clamp(delta(params - 1), -df, df);
    // Gauss-Newton converges quadratically here, so after a step under 1e-6
    // of the frequency what is left is near 1e-12 of it, far below any
    // frequency tolerance; the normal equations of this last step serve for
    // the covariance.
    constexpr double kRelativeStepTolerance = 1e-6;
    converged = std::abs(delta(params - 1)) < kRelativeStepTolerance * f;
  }
  if (!converged) accumulate(params, &ss);
  if (!(f > 0.0) || !std::isfinite(f)) return est;

  const double variance = ss / (n - params);
  ParamVector unit_solution;
  for (int a = 0; a < params; ++a) jtr[a] = (a == params - 1) ? 1.0 : 0.0;
  const double var_f = solve(params, &unit_solution) ? variance * unit_solution(params - 1) : 0.0;

  // Peak-to-peak of the periodic part over one period.
  const DepthTable& table = depth_table();
  double lo = 0.0, hi = 0.0;
  for (int k = 0; k < kDepthSamples; ++k) {
    double v = 0.0;
    for (int h = 1; h <= harmonics; ++h) {
      const int at = kBaselineTerms + 2 * (h - 1);
      const int i = (h * k) % kDepthSamples;
      v += p[at] * table.cos[i] + p[at + 1] * table.sin[i];
    }
    lo = (k == 0) ? v : std::min(lo, v);
    hi = (k == 0) ? v : std::max(hi, v);
  }

  est.period_rows = 1.0 / f;
  est.period_sigma_rows = std::sqrt(std::max(var_f, 0.0)) / (f * f);
  // The fit must agree with the stripes' own edges (issue 12: over 1.5-2
  // periods a fit can settle 30 % short of the period). Over few periods the
  // harmonic model's truncation moves the fit by up to a few per cent while
  // the edges of a clean profile give the period exactly, so agreement is
  // asked to within 3 % there; over many, a harmonic lock is what to catch.
  // Short periods have too few rows between edges to place them; there the
  // disc spans many periods and the fit stands alone.
  const double mismatch_limit = s.span < kFewPeriods * est.period_rows ? kMaxTransitionMismatchFewPeriods
                                                                       : kMaxTransitionMismatch;
  est.transitions_agree = est.period_rows < kMinTransitionCheckedPeriodRows ||
                          (est.transition_period_rows > 0.0 &&
                           std::abs(est.period_rows / est.transition_period_rows - 1.0) <= mismatch_limit);
  est.periodicity = std::clamp(1.0 - ss / baseline_ss, 0.0, 1.0);
  est.modulation_depth = mean_level > 0.0 ? (hi - lo) / mean_level : 0.0;
  est.harmonics = harmonics;
  return est;
}

}  // namespace vlp
