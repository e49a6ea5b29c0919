#include "core/bloom_stripes.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/halo_rows.h"
#include "core/light_bloom.h"
#include "core/pixel_kernels.h"
#include "core/stripe_period.h"

namespace vlp {
namespace {

// A symmetric box of fractional length `length` (weights 1 inside, the
// fraction at both ends; they sum to `length`), zero outside the profile:
// averages a component of exactly that period away. The halo's profile is
// near zero at both ends, so the zero padding costs nothing.
std::vector<double> box_filter(const std::vector<double>& f, double length) {
  const double half = 0.5 * length;
  const int reach = static_cast<int>(std::ceil(half));
  std::vector<double> w(static_cast<std::size_t>(reach) + 1);
  for (int k = 0; k <= reach; ++k) w[static_cast<std::size_t>(k)] = std::clamp(half - (k - 0.5), 0.0, 1.0);
  const int n = static_cast<int>(f.size());
  std::vector<double> out(f.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int k = -reach; k <= reach; ++k) {
      const int j = i + k;
      if (j >= 0 && j < n) s += w[static_cast<std::size_t>(std::abs(k))] * f[static_cast<std::size_t>(j)];
    }
    out[static_cast<std::size_t>(i)] = s / length;
  }
  return out;
}

// Midpoint of the two crossings of half the maximum, walking out from the
// maximum, with linear interpolation; nullopt when a side never falls to
// half within the profile.
std::optional<double> half_maximum_midpoint(const std::vector<double>& f) {
  if (f.size() < 3) return std::nullopt;
  const auto top = std::max_element(f.begin(), f.end());
  const double half = 0.5 * *top;
  if (!(half > 0.0)) return std::nullopt;
  const int n = static_cast<int>(f.size());
  const int peak = static_cast<int>(top - f.begin());
  int l = peak;
  while (l > 0 && f[static_cast<std::size_t>(l)] >= half) --l;
  int r = peak;
  while (r < n - 1 && f[static_cast<std::size_t>(r)] >= half) ++r;
  if (f[static_cast<std::size_t>(l)] >= half || f[static_cast<std::size_t>(r)] >= half) return std::nullopt;
  auto cross = [&](int below, int above) {
    const double a = f[static_cast<std::size_t>(below)], b = f[static_cast<std::size_t>(above)];
    return below + (half - a) / (b - a) * (above - below);
  };
  return 0.5 * (cross(l, l + 1) + cross(r, r - 1));
}

}  // namespace

std::optional<Detection> decode_bloom(const GrayImageView& crop, const Blob& core, double background,
                                      const Roi& roi, const CameraModel& camera, const StripeDecoderConfig& config,
                                      const BloomConfig& bloom) {
  if (crop.empty()) return std::nullopt;
  const double peak = box_peak(crop, core);
  // The halo at its faintest level that the crop holds whole: a crop cut at
  // a slightly brighter level (the ROI extractor's) holds it at a doubled one.
  std::optional<Blob> fitted;
  double above = std::max(bloom.min_level_dn, bloom.level_fraction * (peak - background));
  for (int attempt = 0; attempt < bloom.max_level_doublings + 1 && !fitted; ++attempt, above *= 2.0) {
    const double level = background + above;
    if (level >= peak) break;
    const BloomRule rule{static_cast<std::uint8_t>(std::clamp(std::ceil(level), 1.0, 255.0)),
                         config.max_stripe_gap_rows, std::max(crop.width_px, crop.height_px)};
    const std::optional<Bloom> halo = find_bloom(crop, core, rule);
    if (!halo) break;
    const Blob& b = halo->box;
    const bool cut = b.x_min == 0 || b.y_min == 0 || b.x_max == crop.width_px - 1 || b.y_max == crop.height_px - 1;
    if (!cut) fitted = b;
  }
  if (!fitted) return std::nullopt;
  const Blob& h = *fitted;
  if (h.width() <= core.width() && h.height() <= core.height()) return std::nullopt;

  // Row sums p(y) and column sums c(x) above the background over the halo's
  // columns. The stripes go on fainter above and below the level's box:
  // the rows up to half its height beyond it that the crop holds are summed
  // too (E^2 weighs the faint ones down).
  const int extension = h.height() / 2;
  const int y_first = std::max(h.y_min - extension, 0);
  const int rows = std::min(h.y_max + extension, crop.height_px - 1) - y_first + 1, cols = h.width();
  std::vector<double> p(static_cast<std::size_t>(rows)), c(static_cast<std::size_t>(cols), 0.0);
  for (int i = 0; i < rows; ++i) {
    const std::uint8_t* row = crop.row(y_first + i) + h.x_min;
    p[static_cast<std::size_t>(i)] = static_cast<double>(pixel::row_sum(row, cols)) - cols * background;
    for (int j = 0; j < cols; ++j) c[static_cast<std::size_t>(j)] += row[j] - background;
  }

  Detection d;
  d.kind = LightKind::kUnmodulated;
  d.u_px = roi.x_px + 0.5 * (h.x_min + h.x_max);
  d.v_px = roi.y_px + 0.5 * (h.y_min + h.y_max);
  d.diameter_px = std::max(h.width(), h.height());
  d.centre_sigma_px = 0.5 * d.diameter_px;
  d.diameter_sigma_px = d.diameter_px;  // no depth from a halo's size (see the header)
  d.confidence = 0.0;

  // The halo path keeps asking for two periods across the halo: the disc
  // path's reading of 1.5 (StripeDecoderConfig::min_periods) rests on checks
  // it applies itself (stripe edges, depth, periodicity under two periods)
  // that were never measured on halos.
  constexpr double kMinHaloPeriods = 2.0;
  constexpr double kHaloPeriodsWithoutEdgeCheck = 4.0;
  const double min_periods = std::max(config.min_periods, kMinHaloPeriods);
  PeriodConfig period_config;
  period_config.min_period_rows = config.min_period_rows;
  period_config.min_periods = min_periods;
  RowProfile raw;
  raw.row_offset = y_first;
  raw.value = p;
  raw.weight.assign(p.size(), 1.0);
  const Expected<PeriodEstimate> first = estimate_period(raw, period_config);
  if (!first || !(first->period_rows >= config.min_period_rows)) {
    if (!first) d.kind = LightKind::kTooSmall;
    return d;
  }

  // The envelope E(y): two passes of a one-period box take most of the
  // stripes out; enough for the centre's row and to start the fit of the
  // rows' levels (core/halo_rows.h), not to divide the stripes out.
  const std::vector<double> envelope = box_filter(box_filter(p, first->period_rows), first->period_rows);
  const double envelope_max = *std::max_element(envelope.begin(), envelope.end());
  if (!(envelope_max > 0.0)) return d;
  const std::optional<double> u = half_maximum_midpoint(c);
  const std::optional<double> v = half_maximum_midpoint(envelope);
  if (!u || !v) return d;
  // The row sums over their envelope: they stand in for the rows' levels
  // where those are not trusted (below).
  RowProfile flat;
  flat.row_offset = y_first;
  flat.value.assign(p.size(), 0.0);
  flat.weight.assign(p.size(), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = envelope[i];
    if (e < bloom.min_envelope_fraction * envelope_max) continue;
    flat.value[i] = p[i] / e;
    // Row noise is about constant, so the flattened row's variance goes as 1 / E^2.
    flat.weight[i] = (e / envelope_max) * (e / envelope_max);
  }
  const Blob region{h.x_min, y_first, h.x_max, y_first + rows - 1, 0};
  HaloRowsConfig rows_config;
  rows_config.min_weight_fraction = bloom.min_envelope_fraction;
  const RowProfile levels =
      halo_row_levels(crop, region, background, h.x_min + *u, y_first + *v, rows_config);
  Expected<PeriodEstimate> period = make_error(ErrorCode::kNoSolution, "no halo rows");
  if (!levels.value.empty()) period = estimate_period(levels, period_config);
  // The levels assume a radially symmetric halo. Where a flare breaks that
  // (an LED far off axis, an oblique view), rows the model misreads can
  // make their period a multiple of the stripes'. A period that is no
  // refinement of the row sums' own (the right harmonic in most halos, a
  // few per cent off) is checked against the flattened row sums' reading
  // (biased by up to ~2 %, see core/halo_rows.h), and the more periodic of
  // the two profiles wins: a flare's misread rows break the levels' period,
  // a first reading at twice the period leaves the levels' intact.
  constexpr double kMaxPeriodRefinement = 0.2;
  const bool refines = period && std::abs(period->period_rows / first->period_rows - 1.0) <= kMaxPeriodRefinement;
  if (!refines) {
    Expected<PeriodEstimate> flattened = estimate_period(flat, period_config);
    if (flattened && (!period || flattened->periodicity > period->periodicity)) period = std::move(flattened);
  }
  if (!period) {
    d.kind = LightKind::kTooSmall;
    return d;
  }
  const PeriodEstimate& est = *period;
  // Over few periods the period must agree with the stripes' own edges
  // (stripe_period.h): a uniform disc of 1.2 periods, which the disc path
  // refuses, is read here as a halo, and its fit can settle anywhere
  // (1633-1688 Hz, 4444 Hz for a 1500 Hz LED). Over many, a real halo's
  // levels (core/halo_rows.h) cross their half-way level in its noisy wings
  // too, so the edges' spacing says nothing there (a bare LED of ten
  // periods across in a real photo fails it) while the fit has periods
  // enough to stand alone.
  const bool edges_needed = h.height() < kHaloPeriodsWithoutEdgeCheck * est.period_rows;
  const bool periodic = est.period_rows >= config.min_period_rows && est.periodicity >= config.min_periodicity &&
                        est.modulation_depth >= config.min_modulation_depth &&
                        (est.transitions_agree || !edges_needed);
  if (!periodic) {
    d.confidence = 0.0;
    return d;
  }
  if (h.height() < min_periods * est.period_rows) {
    d.kind = LightKind::kTooSmall;
    return d;
  }

  d.u_px = roi.x_px + h.x_min + *u;
  d.v_px = roi.y_px + y_first + *v;
  // Model error, not statistics: the halo's symmetry (a lens's coma off axis)
  // and JPEG blocks move the half-maximum crossings by a few tenths of a pixel.
  constexpr double kBloomCentreSigmaPx = 0.5;
  d.centre_sigma_px = std::max(config.min_centre_sigma_px, kBloomCentreSigmaPx);

  d.kind = LightKind::kModulated;
  d.period_rows = est.period_rows;
  const double period_sigma = std::max(est.period_sigma_rows, config.min_period_relative_sigma * est.period_rows);
  d.frequency_hz = 1.0 / (est.period_rows * camera.line_time_s);
  d.frequency_sigma_hz = d.frequency_hz * period_sigma / est.period_rows;
  const double periods_factor = std::clamp(h.height() / (4.0 * est.period_rows), 0.0, 1.0);
  d.confidence = std::clamp(est.periodicity * (0.5 + 0.5 * periods_factor), 0.0, 1.0);
  return d;
}

std::optional<Detection> halo_reading(const GrayImageView& crop, const Blob& core, double background, const Roi& roi,
                                      const CameraModel& camera, const StripeDecoderConfig& config,
                                      const Detection& disc_reading) {
  const bool disc_modulated = disc_reading.kind == LightKind::kModulated;
  if (disc_modulated && box_peak(crop, core) < kClippedCoreDn) return std::nullopt;
  std::optional<Detection> halo = decode_bloom(crop, core, background, roi, camera, config);
  if (!halo || halo->kind != LightKind::kModulated) return std::nullopt;
  if (disc_modulated && halo->diameter_px < kMinHaloOverDisc * disc_reading.diameter_px) return std::nullopt;
  return halo;
}

}  // namespace vlp
