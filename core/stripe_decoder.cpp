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
  if (!(config.min_diameter_px > 0.0) || !(config.min_periods >= 1.0) ||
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

  const double peak = robust_peak(crop, blob.x_min, blob.x_max, blob.y_min, blob.y_max);
  const DiscEdges edges = find_disc_edges(crop, blob, background, peak);
  const Expected<CircleFit> fitted = fit_circle(edges.points);
  if (!fitted) {
    // Bright but no circle through its rows' edges: not one of our discs.
    d.kind = LightKind::kUnmodulated;
    return d;
  }
  const CircleFit& fit = *fitted;
  const double diameter = 2.0 * fit.radius_px;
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

  // A light far from square that the crop does not cut is no disc of ours
  // (a strip light). Dark stripes shorten a disc's box by at most one period,
  // and a measurable disc spans two, so its box aspect stays under two.
  constexpr double kMaxDiscBoxAspect = 2.2;
  const bool box_cut = blob.x_min == 0 || blob.y_min == 0 || blob.x_max == crop.width_px - 1 ||
                       blob.y_max == crop.height_px - 1;
  const double box_aspect = static_cast<double>(std::max(blob.width(), blob.height())) /
                            std::min(blob.width(), blob.height());
  if (!box_cut && box_aspect > kMaxDiscBoxAspect) {
    d.kind = LightKind::kUnmodulated;
    return d;
  }

  // Cut off: the fitted edge must keep clear of the crop's outermost pixels.
  const double clearance = config.cut_off_tolerance_px;
  const bool cut_off = edges.touches_border || fit.cx_px - fit.radius_px < clearance ||
                       fit.cy_px - fit.radius_px < clearance ||
                       fit.cx_px + fit.radius_px > crop.width_px - 1 - clearance ||
                       fit.cy_px + fit.radius_px > crop.height_px - 1 - clearance;
  if (cut_off) {
    d.kind = LightKind::kCutOff;
    d.centre_sigma_px = std::max(d.centre_sigma_px, 0.25 * diameter);
    d.diameter_sigma_px = std::max(d.diameter_sigma_px, 0.25 * diameter);
    d.confidence = 0.1;
    return d;
  }
  if (diameter < config.min_diameter_px) {
    d.kind = LightKind::kTooSmall;
    return d;
  }

  // Disc shape: the blob's box must match the circle (a strip light fits a
  // circle through its ends but is far shorter than that circle) and the
  // edges must lie on it. Dark stripes may hide the disc's top and bottom.
  const double width_ratio = blob.width() / diameter;
  const double height_floor = std::max(diameter - 2.0 * config.max_stripe_gap_rows,
                                       diameter / config.max_aspect_ratio);
  const double residual_limit = std::max(0.5, config.max_circle_residual_fraction * fit.radius_px);
  const bool disc_shaped = width_ratio < config.max_aspect_ratio &&
                           width_ratio > 1.0 / config.max_aspect_ratio &&
                           blob.height() >= height_floor - 1.0 &&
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
  const bool periodic = p.period_rows >= config.min_period_rows &&
                        p.periodicity >= config.min_periodicity &&
                        p.modulation_depth >= config.min_modulation_depth;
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
    detections.push_back(light);
  }
  return detections;
}

}  // namespace vlp
