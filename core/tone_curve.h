#pragma once
// The camera's tone curve, as the disc fit undoes it. An image pipeline
// that encodes its output (sRGB-like: gamma 2.2) makes every pixel's value
// a concave function of the light; the half-plateau crossing of a blurred
// edge then lies outside the true edge (by 0.78 blur sigmas at gamma 2.2:
// 1.4 px per side at a 1.8 px PSF, the disc 2 % too large and the LED 5 cm
// too near at 2.5 m). The recording format carries no tone curve, so the
// decoder measures it on each striped disc.
//
// How: an LED's 50 %-duty square wave, integrated over any exposure and
// blurred by any symmetric PSF, is antisymmetric in the light it gives
// each row: rows half a period apart sum to the same light, bright plus
// dark. Through a gamma they do not (the curve is concave), so gamma is
// the exponent that makes value^gamma of the disc's row profile sum to a
// constant (a straight line, for vignetting across the disc) half a period
// apart. Saturated rows carry no level and are left out.

#include <array>
#include <cstdint>

#include "core/expected.h"
#include "core/stripe_period.h"

namespace vlp {

inline constexpr double kMinToneGamma = 0.5;
inline constexpr double kMaxToneGamma = 3.0;

// value (0..255) -> linear light, 255 (value / 255)^gamma.
class ToneCurve {
 public:
  explicit ToneCurve(double gamma = 1.0);
  double gamma() const { return gamma_; }
  bool linear() const { return gamma_ == 1.0; }
  double at(std::uint8_t value) const { return table_[value]; }
  // Between table entries, linearly (a background or a plateau is a mean).
  double at(double value) const;

 private:
  double gamma_ = 1.0;
  std::array<double, 256> table_{};
};

struct ToneEstimateOptions {
  // Rows at or above this are clipped (their light is unknown).
  double saturation_level = 250.0;
  // At least this many pairs of rows half a period apart.
  int min_pairs = 12;
  // The swing of the profile, in values, below which no curve is visible.
  double min_swing = 20.0;
};

struct ToneEstimate {
  double gamma = 1.0;
  // Residual of the half-period sums about their line, over the profile's
  // spread, at the estimate and for a linear output (gamma 1).
  double misfit = 0.0;
  double linear_misfit = 0.0;
  int pairs = 0;
};

// Gamma in [kMinToneGamma, kMaxToneGamma] of the row profile `profile`
// (raw values, background not subtracted: the background is part of the
// light) of stripes `period_rows` long. kNoSolution when too few unclipped
// pairs or too small a swing; kInvalidArgument for a non-positive period.
Expected<ToneEstimate> estimate_tone_gamma(const RowProfile& profile, double period_rows,
                                           const ToneEstimateOptions& options = {});

}  // namespace vlp
