#include "core/stripe_decoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "core/bloom_stripes.h"
#include "core/disc_fit.h"
#include "core/light_blobs.h"
#include "core/pixel_kernels.h"
#include "core/stripe_period.h"
#include "core/tone_curve.h"

namespace vlp {
namespace {

Status check_inputs(const GrayImageView& crop, const Roi& roi, const CameraModel& camera,
                    const StripeDecoderConfig& config) {
  if (crop.empty()) return make_error(ErrorCode::kInvalidArgument, "crop is empty");
  if (crop.stride_bytes < crop.width_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      "crop stride " + std::to_string(crop.stride_bytes) + " < width " +
                          std::to_string(crop.width_px));
  }
  if (crop.width_px > kMaxCropWidthPx || crop.height_px > kMaxCropHeightPx ||
      static_cast<long>(crop.width_px) * crop.height_px > kMaxCropPixels) {
    return make_error(ErrorCode::kLimitExceeded,
                      "crop " + std::to_string(crop.width_px) + "x" + std::to_string(crop.height_px) +
                          " exceeds " + std::to_string(kMaxCropWidthPx) + "x" +
                          std::to_string(kMaxCropHeightPx) + " / " + std::to_string(kMaxCropPixels) +
                          " pixels");
  }
  if (roi.width_px != crop.width_px || roi.height_px != crop.height_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      "ROI " + std::to_string(roi.width_px) + "x" + std::to_string(roi.height_px) +
                          " differs from crop " + std::to_string(crop.width_px) + "x" +
                          std::to_string(crop.height_px));
  }
  if (camera.width_px <= 0 || camera.height_px <= 0 || camera.width_px > kMaxSensorWidthPx ||
      camera.height_px > kMaxSensorHeightPx) {
    return make_error(ErrorCode::kInvalidArgument,
                      "camera sensor " + std::to_string(camera.width_px) + "x" +
                          std::to_string(camera.height_px) + " out of range");
  }
  if (roi.x_px < 0 || roi.y_px < 0 || roi.x_px > camera.width_px - roi.width_px ||
      roi.y_px > camera.height_px - roi.height_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      "ROI at (" + std::to_string(roi.x_px) + ", " + std::to_string(roi.y_px) +
                          ") size " + std::to_string(roi.width_px) + "x" +
                          std::to_string(roi.height_px) + " is outside the " +
                          std::to_string(camera.width_px) + "x" + std::to_string(camera.height_px) +
                          " sensor");
  }
  if (!(camera.line_time_s >= kMinLineTimeS && camera.line_time_s <= kMaxLineTimeS)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "camera line_time_s " + std::to_string(camera.line_time_s) + " outside [" +
                          std::to_string(kMinLineTimeS) + ", " + std::to_string(kMaxLineTimeS) + "]");
  }
  if (!(config.min_diameter_px > 0.0) || !(config.min_periods >= 1.5) ||
      !(config.min_period_rows >= kMinStripePeriodRows) || !(config.segment_fraction > 0.0) ||
      !(config.segment_fraction < 0.5) || config.max_stripe_gap_rows < 0) {
    return make_error(ErrorCode::kInvalidArgument, "stripe decoder config out of range");
  }
  return Status::Ok();
}

// Median of the crop's outermost rows and columns: the crop carries a
// margin around its lights, so most of its border is background.
double border_median(const GrayImageView& crop) {
  std::array<int, 256> histogram{};
  int count = 0;
  auto add_row = [&](int y) {
    const std::uint8_t* row = crop.row(y);
    for (int x = 0; x < crop.width_px; ++x) ++histogram[row[x]];
    count += crop.width_px;
  };
  add_row(0);
  if (crop.height_px > 1) add_row(crop.height_px - 1);
  for (int y = 1; y + 1 < crop.height_px; ++y) {
    ++histogram[crop.at(0, y)];
    ++count;
    if (crop.width_px > 1) {
      ++histogram[crop.at(crop.width_px - 1, y)];
      ++count;
    }
  }
  int seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += histogram[static_cast<std::size_t>(v)];
    if (2 * seen >= count) return v;
  }
  return 255.0;
}

// The brightest plateau in the columns [x0, x1] of rows [y0, y1]: the third
// largest row maximum, so that a hot pixel or two do not set it.
double robust_peak(const GrayImageView& crop, int x0, int x1, int y0, int y1) {
  std::array<int, 3> top{0, 0, 0};
  for (int y = y0; y <= y1; ++y) {
    const int m = pixel::row_max(crop.row(y) + x0, x1 - x0 + 1);
    if (m > top[2]) {
      top[2] = m;
      std::sort(top.begin(), top.end(), [](int a, int b) { return a > b; });
    }
  }
  return y1 - y0 >= 2 ? top[2] : top[0];
}

// Whether the profile swings by much more than an unmodulated disc's
// (whose rows differ only by noise): peak-to-peak over the mean above
// background at several times the periodic threshold.
bool strongly_striped(const RowProfile& profile, double min_modulation_depth) {
  constexpr double kMinRowPixels = 3.0;
  constexpr double kStrongFactor = 5.0;
  double lo = 0.0, hi = 0.0, sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < profile.value.size(); ++i) {
    if (profile.weight[i] < kMinRowPixels) continue;
    const double v = profile.value[i];
    lo = n == 0 ? v : std::min(lo, v);
    hi = n == 0 ? v : std::max(hi, v);
    sum += v;
    ++n;
  }
  return n > 0 && sum > 0.0 && (hi - lo) / (sum / n) >= kStrongFactor * min_modulation_depth;
}

// Whether a fitted circle can stand for a light of this crop: centred on
// it and no wider than it.
bool circle_within_crop(const CircleFit& fit, const GrayImageView& crop) {
  return fit.cx_px >= 0.0 && fit.cx_px <= crop.width_px - 1 && fit.cy_px >= 0.0 && fit.cy_px <= crop.height_px - 1 &&
         2.0 * fit.radius_px <= std::max(crop.width_px, crop.height_px);
}

// The decoder's promise to every consumer, checked last so that no path can
// break it: a finite centre on the crop (so on the sensor) and a positive
// diameter no larger than the crop.
bool within_crop(const Detection& d, const Roi& roi) {
  return std::isfinite(d.u_px) && std::isfinite(d.v_px) && d.u_px >= roi.x_px &&
         d.u_px <= roi.x_px + roi.width_px - 1 && d.v_px >= roi.y_px && d.v_px <= roi.y_px + roi.height_px - 1 &&
         d.diameter_px > 0.0 && d.diameter_px <= std::max(roi.width_px, roi.height_px);
}

// Harsh imaging: through a gamma-encoded output the half-plateau crossings
// lie outside the true edges and the disc looks too large (2 % at gamma
// 2.2 and a 1.8 px PSF: the LED 5 cm too near at 2.5 m). Measure the curve
// on the stripes and, if it is not linear, fit the edges again half-way in
// light (tone_curve.h). Leaves `d` as it is when the curve cannot be seen
// or the refit fails.
void correct_for_tone(const GrayImageView& crop, const Blob& blob, double background, double peak,
                      const CircleFit& fit, double period_rows, const Roi& roi, const StripeDecoderConfig& config,
                      Detection& d) {
  if (!config.correct_tone) return;
  // Chords kept clear of the edge's blur (3 sigma of a 2 px PSF), whose
  // dimming is no part of the stripes.
  constexpr double kToneMarginPx = 6.0;
  const RowProfile profile = chord_row_profile(crop, fit.cx_px, fit.cy_px, fit.radius_px, kToneMarginPx);
  const Expected<ToneEstimate> tone = estimate_tone_gamma(profile, period_rows);
  if (!tone || std::abs(tone->gamma - 1.0) < config.min_tone_gamma_departure) return;
  const ToneCurve curve(tone->gamma);
  const DiscEdges edges = find_disc_edges(crop, blob, background, peak, {}, &curve);
  const Expected<CircleFit> refit = fit_circle(edges.points);
  if (!refit || !circle_within_crop(*refit, crop)) return;
  const CircleFit& f = *refit;
  const double clearance = config.cut_off_tolerance_px;
  if (f.cx_px - f.radius_px < clearance || f.cy_px - f.radius_px < clearance ||
      f.cx_px + f.radius_px > crop.width_px - 1 - clearance || f.cy_px + f.radius_px > crop.height_px - 1 - clearance)
    return;
  d.u_px = roi.x_px + f.cx_px;
  d.v_px = roi.y_px + f.cy_px;
  d.diameter_px = 2.0 * f.radius_px;
  d.centre_sigma_px =
      std::max(config.min_centre_sigma_px, std::sqrt(std::max(f.covariance(0, 0), f.covariance(1, 1))));
  d.diameter_sigma_px = std::max({d.diameter_sigma_px, config.min_diameter_sigma_px,
                                  2.0 * std::sqrt(std::max(f.covariance(2, 2), 0.0))});
}

Detection decode_light(const GrayImageView& crop, const Blob& blob, double background,
                       const Roi& roi, const CameraModel& camera, const StripeDecoderConfig& config) {
  Detection d;
  // Until a fit says better: the box.
  d.u_px = roi.x_px + 0.5 * (blob.x_min + blob.x_max);
  d.v_px = roi.y_px + 0.5 * (blob.y_min + blob.y_max);
  d.diameter_px = std::max(blob.width(), blob.height());
  d.centre_sigma_px = 0.5 * d.diameter_px;
  d.diameter_sigma_px = 0.5 * d.diameter_px;
  d.confidence = 0.0;
  if (d.diameter_px < config.min_diameter_px) {
    d.kind = LightKind::kTooSmall;
    return d;
  }

  // A light that reaches the crop's side is cut by it (crops carry a margin
  // around whole lights; a full frame's sides are the sensor's), whatever a
  // circle through its edges says.
  const bool box_cut = blob.x_min == 0 || blob.y_min == 0 || blob.x_max == crop.width_px - 1 ||
                       blob.y_max == crop.height_px - 1;
  const double peak = robust_peak(crop, blob.x_min, blob.x_max, blob.y_min, blob.y_max);
  const DiscEdges edges = find_disc_edges(crop, blob, background, peak);
  const Expected<CircleFit> fitted = fit_circle(edges.points);
  if (!fitted) {
    // Bright but no circle through its rows' edges: not one of our discs,
    // or too little of one. The box stands for it.
    d.kind = box_cut ? LightKind::kCutOff : LightKind::kUnmodulated;
    return d;
  }
  const CircleFit& fit = *fitted;
  const double diameter = 2.0 * fit.radius_px;

  // A light far from square that the crop does not cut is no disc of ours
  // (a strip light). Dark stripes shorten a disc's box by at most one period
  // (half of one at each end), and a measurable disc spans 1.5, so a third
  // of it remains: its box aspect stays under three. The box describes a
  // light beyond that better than a circle through its ends.
  constexpr double kMaxDiscBoxAspect = 3.2;
  const double box_aspect = static_cast<double>(std::max(blob.width(), blob.height())) /
                            std::min(blob.width(), blob.height());
  if (!box_cut && box_aspect > kMaxDiscBoxAspect) {
    d.kind = LightKind::kUnmodulated;
    return d;
  }

  // Cut off: the fitted edge must keep clear of the crop's outermost pixels.
  const double clearance = config.cut_off_tolerance_px;
  const bool cut_off = box_cut || edges.touches_border || fit.cx_px - fit.radius_px < clearance ||
                       fit.cy_px - fit.radius_px < clearance ||
                       fit.cx_px + fit.radius_px > crop.width_px - 1 - clearance ||
                       fit.cy_px + fit.radius_px > crop.height_px - 1 - clearance;
  if (cut_off) {
    d.kind = LightKind::kCutOff;
    d.confidence = 0.1;
    // The circle of a partial arc may be centred beyond the crop or larger
    // than it; a detection never is (its consumers place it on the sensor),
    // so then the visible part's box stands for the light.
    if (!circle_within_crop(fit, crop)) return d;
    d.u_px = roi.x_px + fit.cx_px;
    d.v_px = roi.y_px + fit.cy_px;
    d.diameter_px = diameter;
    d.centre_sigma_px = std::max(std::sqrt(std::max(fit.covariance(0, 0), fit.covariance(1, 1))), 0.25 * diameter);
    d.diameter_sigma_px = std::max(2.0 * std::sqrt(std::max(fit.covariance(2, 2), 0.0)), 0.25 * diameter);
    return d;
  }

  d.u_px = roi.x_px + fit.cx_px;
  d.v_px = roi.y_px + fit.cy_px;
  d.diameter_px = diameter;
  d.centre_sigma_px = std::max(config.min_centre_sigma_px,
                               std::sqrt(std::max(fit.covariance(0, 0), fit.covariance(1, 1))));
  d.diameter_sigma_px =
      std::max(config.min_diameter_sigma_px, 2.0 * std::sqrt(std::max(fit.covariance(2, 2), 0.0)));
  if (edges.saturated) {
    // Half of a clipped plateau is not half of the edge: the diameter is
    // biased outwards by an amount the fit cannot see.
    constexpr double kSaturatedDiameterSigmaPx = 0.5;
    d.diameter_sigma_px = std::max(d.diameter_sigma_px, kSaturatedDiameterSigmaPx);
  }

  if (diameter < config.min_diameter_px) {
    d.kind = LightKind::kTooSmall;
    return d;
  }

  // Disc shape: the blob's box must match the circle (a strip light fits a
  // circle through its ends but is far shorter than that circle) and the
  // edges must lie on it. Dark stripes may hide the disc's top and bottom:
  // by up to max_stripe_gap_rows each, and by a half period each once the
  // period is known (below).
  const double width_ratio = blob.width() / diameter;
  const double height_floor = std::max(diameter - 2.0 * config.max_stripe_gap_rows,
                                       diameter / config.max_aspect_ratio);
  const double residual_limit = std::max(0.5, config.max_circle_residual_fraction * fit.radius_px);
  const bool round = width_ratio < config.max_aspect_ratio && width_ratio > 1.0 / config.max_aspect_ratio &&
                     fit.rms_residual_px <= residual_limit;
  const double shape_quality = std::clamp(1.0 - fit.rms_residual_px / (2.0 * residual_limit), 0.0, 1.0);

  // Stripe period from the chord-normalised row profile. The inner margin
  // keeps the soft edge (blur plus pixel) out of the chord means.
  constexpr double kInnerMarginPx = 2.5;
  RowProfile profile = chord_row_profile(crop, fit.cx_px, fit.cy_px, fit.radius_px, kInnerMarginPx);
  for (double& v : profile.value) v -= background;
  PeriodConfig period_config;
  period_config.min_period_rows = config.min_period_rows;
  period_config.min_periods = config.min_periods;
  const Expected<PeriodEstimate> period = estimate_period(profile, period_config);
  if (!period) {
    d.kind = LightKind::kTooSmall;
    return d;
  }
  const PeriodEstimate& p = *period;
  const bool fits_stripes = p.period_rows >= config.min_period_rows &&
                            p.periodicity >= config.min_periodicity &&
                            p.modulation_depth >= config.min_modulation_depth;
  // Under two periods a shading or a single bright band can pass for
  // stripes; an LED's stripes there still swing from dark to full (depth
  // near 2) and explain nearly all of the profile.
  constexpr double kMinFewPeriodsDepth = 0.5;
  constexpr double kMinFewPeriodsPeriodicity = 0.8;
  const bool few_periods = diameter < 2.0 * p.period_rows;
  const bool periodic = fits_stripes && p.transitions_agree &&
                        (!few_periods || (p.modulation_depth >= kMinFewPeriodsDepth &&
                                          p.periodicity >= kMinFewPeriodsPeriodicity));
  // Dark half periods at both ends leave diameter - period rows lit.
  const double lit_floor = periodic ? std::min(height_floor, diameter - p.period_rows - 2.0) : height_floor;
  const bool disc_shaped = round && blob.height() >= lit_floor - 1.0;
  if (disc_shaped && !periodic && strongly_striped(profile, config.min_modulation_depth)) {
    // Stripes plainly there, but too few rows to measure their period.
    d.kind = LightKind::kTooSmall;
    return d;
  }
  if (!disc_shaped || !periodic) {
    d.kind = LightKind::kUnmodulated;
    d.confidence = disc_shaped ? p.periodicity * shape_quality : 0.0;
    return d;
  }
  if (diameter < config.min_periods * p.period_rows) {
    d.kind = LightKind::kTooSmall;
    return d;
  }

  correct_for_tone(crop, blob, background, peak, fit, p.period_rows, roi, config, d);
  d.kind = LightKind::kModulated;
  d.period_rows = p.period_rows;
  const double period_sigma =
      std::max(p.period_sigma_rows, config.min_period_relative_sigma * p.period_rows);
  d.frequency_hz = 1.0 / (p.period_rows * camera.line_time_s);
  d.frequency_sigma_hz = d.frequency_hz * period_sigma / p.period_rows;
  // More periods across the disc, a cleaner fit: more confidence.
  const double periods_factor = std::clamp(diameter / (4.0 * p.period_rows), 0.0, 1.0);
  d.confidence = std::clamp(p.periodicity * shape_quality * (0.5 + 0.5 * periods_factor), 0.0, 1.0);
  return d;
}

}  // namespace

Expected<std::vector<Detection>> decode_crop(const GrayImageView& crop, const Roi& roi_in_sensor,
                                             const CameraModel& camera,
                                             const StripeDecoderConfig& config) {
  if (Status s = check_inputs(crop, roi_in_sensor, camera, config); !s) return s.error();

  std::vector<Detection> detections;
  const double background = border_median(crop);
  const double peak = robust_peak(crop, 0, crop.width_px - 1, 0, crop.height_px - 1);
  if (peak - background < config.min_contrast) return detections;

  const double level = background + config.segment_fraction * (peak - background);
  const auto threshold = static_cast<std::uint8_t>(std::clamp(std::ceil(level), 1.0, 255.0));
  const std::vector<Blob> blobs =
      find_blobs(crop, threshold, BlobMergeRule{0.5, config.max_stripe_gap_rows});
  for (const Blob& blob : blobs) {
    if (static_cast<int>(detections.size()) >= kMaxLightsPerCrop) break;
    // Specks (noise, hot pixels) are not lights at all.
    constexpr int kMinLightPixels = 4;
    if (blob.pixel_count < kMinLightPixels) continue;
    Detection light = decode_light(crop, blob, background, roi_in_sensor, camera, config);
    // A saturated core in a wide halo (a bare LED): read across the halo.
    if (std::optional<Detection> halo = halo_reading(crop, blob, background, roi_in_sensor, camera, config, light))
      light = *halo;
    if (!within_crop(light, roi_in_sensor)) continue;  // unreachable by construction; never emitted
    detections.push_back(light);
  }
  return detections;
}

}  // namespace vlp
