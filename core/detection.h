#pragma once
// What the decoder finds in a crop: one light, where it is, how large it
// looks and what it blinks at. Produced by core/stripe_decoder.h, consumed by
// the identifier, the solvers, replay (detections.csv) and calibration.

#include <cstdint>
#include <optional>
#include <string>

namespace vlp {

enum class LightKind {
  kModulated,     // periodic stripes found: an LED of the system
  kUnmodulated,   // a light without periodic stripes (ceiling lamp, window)
  kCutOff,        // disc too cut off by the crop or sensor edge to measure
  kTooSmall,      // too few rows or pixels to measure a period
};

const char* to_string(LightKind kind);

struct Detection {
  LightKind kind = LightKind::kUnmodulated;
  // Disc centre in full-sensor-frame pixels (distorted, as imaged).
  double u_px = 0.0;
  double v_px = 0.0;
  double diameter_px = 0.0;
  // 1-sigma uncertainties the solver weighs the measurement with.
  double centre_sigma_px = 0.5;
  double diameter_sigma_px = 0.5;
  // Stripe period along the sensor rows and the frequency it implies,
  // f = 1 / (period_rows * line_time_s). Zero unless kind == kModulated.
  double period_rows = 0.0;
  double frequency_hz = 0.0;
  double frequency_sigma_hz = 0.0;
  // 0..1: how clearly periodic and complete the disc is.
  double confidence = 0.0;
  // Filled by the identifier (core/led_identifier.h).
  std::optional<std::uint32_t> led_id;
};

}  // namespace vlp
