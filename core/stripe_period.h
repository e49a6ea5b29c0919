#pragma once
// Stripe period of a rolling-shutter LED disc with sub-row precision.
//
// The stripes are fixed in sensor rows (time), so the row profile of the
// disc (mean over each row's chord, which removes the disc's shape) is
// periodic in the row index. The period is found coarsely from the
// profile's autocorrelation, refined on a periodogram, then fitted by
// Gauss-Newton with the frequency as a parameter of a fundamental plus
// harmonics over a quadratic baseline: every row of the disc contributes,
// so precision grows with the disc's row extent, not with stripe edges.

#include <vector>

#include "core/expected.h"
#include "core/image.h"

namespace vlp {

inline constexpr int kMaxProfileRows = 16384;
inline constexpr int kMaxStripeHarmonics = 4;
inline constexpr double kMinStripePeriodRows = 2.2;  // just above Nyquist

// One sample per sensor row: row_offset + i is sample i's row. A weight of
// zero marks a row without data (too short a chord).
struct RowProfile {
  double row_offset = 0.0;
  std::vector<double> value;
  std::vector<double> weight;  // proportional to 1 / variance
};

// Mean of the pixels of each row within the circle (cx, cy, radius) shrunk
// by inner_margin_px, so the soft edge does not enter; weight = pixel count.
// Rows within inner_margin_px of the disc's top or bottom get weight zero.
RowProfile chord_row_profile(const GrayImageView& image, double cx_px, double cy_px,
                             double radius_px, double inner_margin_px);

struct PeriodConfig {
  double min_period_rows = 2.5;
  // The disc must span at least this many periods (the longest period
  // searched is the span over this). 1.5 periods always show three stripe
  // edges, which the fit is checked against (transitions_agree).
  double min_periods = 1.5;
  int max_harmonics = 3;  // at most kMaxStripeHarmonics; none above Nyquist
  int max_iterations = 8;
};

struct PeriodEstimate {
  double period_rows = 0.0;
  double period_sigma_rows = 0.0;
  // Fraction of the profile's variance about its baseline explained by the
  // periodic part: near 1 for stripes, near 0 for an unmodulated light.
  double periodicity = 0.0;
  // Peak-to-peak of the periodic part over the mean level (0 when flat).
  double modulation_depth = 0.0;
  int harmonics = 0;
  int rows_used = 0;
  // The stripes' edges: crossings of the half-way level between the
  // profile's dark and bright rows, and twice their mean spacing (0 with
  // fewer than three crossings).
  int transitions = 0;
  double transition_period_rows = 0.0;
  // Whether period_rows agrees with transition_period_rows (within
  // kMaxTransitionMismatchFewPeriods over fewer than kFewPeriods periods,
  // kMaxTransitionMismatch over more; always true for periods under
  // kMinTransitionCheckedPeriodRows). A fit that disagrees with the edges
  // it fitted is not to be trusted with an identity.
  bool transitions_agree = false;
};

// Relative difference allowed between the fitted period and the one its
// edges give (over fewer than kFewPeriods periods, and over more), and the
// shortest period for which the edges are checked.
inline constexpr double kFewPeriods = 2.5;
inline constexpr double kMaxTransitionMismatchFewPeriods = 0.03;
inline constexpr double kMaxTransitionMismatch = 0.10;
inline constexpr double kMinTransitionCheckedPeriodRows = 6.0;

// Fails with kInvalidArgument for a malformed profile (sizes differ, over
// kMaxProfileRows, non-finite), kNoSolution when too few rows or no
// periodic component can be fitted. A flat profile is not an error: it
// returns periodicity ~0, which the caller classifies.
Expected<PeriodEstimate> estimate_period(const RowProfile& profile, const PeriodConfig& config = {});

}  // namespace vlp
