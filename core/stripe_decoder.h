#pragma once
// Server side: every light in one ROI crop -> Detection (centre, diameter,
// stripe period, frequency, kind, confidence). See core/detection.h.
//
// Pipeline per crop: background (median of the crop's border) and peak;
// bright blobs with the stripe bands of one disc merged (light_blobs.h);
// per blob the sub-pixel disc fit (disc_fit.h), the chord-normalised row
// profile and its period (stripe_period.h); classification; for a
// modulated disc, the tone curve measured on its stripes and, when the
// output is not linear, the edges fitted again in light (tone_curve.h).
//
// Kinds (decided here, documented for the consumers):
//  - kTooSmall: diameter below min_diameter_px, fewer than min_periods
//    stripe periods across the disc, or stripes plainly visible but not
//    measured (too few rows, or a period its own stripe edges contradict,
//    PeriodEstimate::transitions_agree). Centre and diameter may be rough.
//  - kCutOff: the light's pixels reach the crop's side, or the fitted disc
//    reaches past the crop by more than cut_off_tolerance_px (whether the
//    crop side is the sensor's edge or not: either way part of the edge is
//    missing). The centre and diameter come from a partial arc (or, when
//    that arc's circle is centred off the crop or is larger than it, from
//    the visible part's box) and must not be used for positioning; no
//    period or frequency is reported (Detection's contract), so such a
//    light never gets an ID.
//  - kUnmodulated: not periodic (periodicity < min_periodicity or
//    modulation depth < min_modulation_depth), or not disc-shaped (a strip
//    light: box aspect over 2.2, box and circle disagree, circle residual
//    too large, or no circle fits its edges; then its box describes it).
//  - kModulated: everything else, with period, frequency and sigmas.
// Every detection lies on its crop, hence on the sensor: a finite centre
// within the crop's pixels and a diameter in (0, the crop's larger side].
// A light that cannot be described so is dropped alone; the crop's other
// lights are still reported.
// The decoder is a pure function; it is safe to call concurrently.

#include <vector>

#include "core/camera_model.h"
#include "core/detection.h"
#include "core/expected.h"
#include "core/image.h"
#include "core/roi.h"

namespace vlp {

inline constexpr int kMaxCropWidthPx = 2048;
inline constexpr int kMaxCropHeightPx = 2048;
inline constexpr long kMaxCropPixels = 1L << 20;
inline constexpr int kMaxLightsPerCrop = 16;

struct StripeDecoderConfig {
  double min_diameter_px = 12.0;
  // Stripe periods across the disc, at least 1.5: three stripe edges,
  // against which the period is checked. Under two periods the stripes
  // must also be deep and explain nearly all of the profile.
  double min_periods = 1.5;
  double min_period_rows = 2.5;      // shorter stripes are not resolved
  double min_periodicity = 0.5;      // see PeriodEstimate::periodicity
  double min_modulation_depth = 0.1; // peak-to-peak / mean of the disc rows
  // Blob segmentation: fraction of the way from background to peak.
  double segment_fraction = 0.3;
  // Below this peak - background the crop holds no light.
  double min_contrast = 20.0;
  // The fitted disc edge must keep this clear of the crop's outermost
  // pixel centres, or the disc is kCutOff.
  double cut_off_tolerance_px = 1.0;
  double max_aspect_ratio = 1.6;              // blob box, not cut off
  double max_circle_residual_fraction = 0.05; // rms residual / radius
  int max_stripe_gap_rows = 24;  // dark gap between bands of one disc
  // Measure the tone curve on each modulated disc and fit its edges in
  // light when the output is not linear (tone_curve.h); gammas within
  // min_tone_gamma_departure of 1 are taken as a linear output.
  bool correct_tone = true;
  double min_tone_gamma_departure = 0.1;
  // Floors under the statistical sigmas: model error the residuals miss.
  double min_centre_sigma_px = 0.03;
  double min_diameter_sigma_px = 0.06;
  double min_period_relative_sigma = 2e-4;
};

// Every light found in `crop`, whose top-left pixel is sensor pixel
// (roi_in_sensor.x_px, roi_in_sensor.y_px); u_px/v_px are in full sensor
// pixels. Errors (kInvalidArgument / kLimitExceeded, naming the value):
// empty crop, stride < width, crop size != ROI size, over kMaxCrop*, ROI
// outside the camera's sensor, camera line time outside its limits.
// An error-free crop with no light gives an empty vector.
Expected<std::vector<Detection>> decode_crop(const GrayImageView& crop, const Roi& roi_in_sensor,
                                             const CameraModel& camera,
                                             const StripeDecoderConfig& config = {});

}  // namespace vlp
