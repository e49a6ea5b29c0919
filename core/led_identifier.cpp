#include "core/led_identifier.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vlp {

const char* to_string(IdOutcome outcome) {
  switch (outcome) {
    case IdOutcome::kMatched: return "matched";
    case IdOutcome::kNoMatch: return "no_match";
    case IdOutcome::kAmbiguous: return "ambiguous";
  }
  return "unknown";
}

IdMatch identify(double frequency_hz, double frequency_sigma_hz, const LedMap& map,
                 const IdentifierConfig& config, const std::optional<PositionHint>& hint) {
  IdMatch match;
  match.error_hz = std::numeric_limits<double>::infinity();
  if (!std::isfinite(frequency_hz) || frequency_hz <= 0.0) return match;
  const double sigma = std::isfinite(frequency_sigma_hz) ? std::max(frequency_sigma_hz, 0.0) : 0.0;
  const double tolerance =
      std::min(std::max(config.tolerance_hz, config.sigma_multiplier * sigma), config.max_tolerance_hz);
  const bool use_hint = hint && hint->xy_m.allFinite() && hint->radius_m >= 0.0;
  const double radius_sq = use_hint ? hint->radius_m * hint->radius_m : 0.0;

  int candidates = 0;
  for (const Led& led : map.leds) {
    const double error = frequency_hz - led.frequency_hz;
    if (use_hint && (led.position_m.head<2>() - hint->xy_m).squaredNorm() > radius_sq) continue;
    const bool within = std::abs(error) <= tolerance;
    if (within) ++candidates;
    // Report the nearest candidate (or the nearest LED when none matched).
    if (std::abs(error) < std::abs(match.error_hz)) {
      match.error_hz = error;
      match.led_id = led.id;
    }
  }
  if (candidates == 0) {
    match.outcome = IdOutcome::kNoMatch;
    match.led_id = 0;
  } else if (candidates == 1) {
    match.outcome = IdOutcome::kMatched;
  } else {
    match.outcome = IdOutcome::kAmbiguous;
    match.led_id = 0;
  }
  return match;
}

void identify_all(std::vector<Detection>& detections, const LedMap& map,
                  const IdentifierConfig& config, const std::optional<PositionHint>& hint) {
  for (Detection& d : detections) {
    d.led_id.reset();
    if (d.kind != LightKind::kModulated) continue;
    const IdMatch m = identify(d.frequency_hz, d.frequency_sigma_hz, map, config, hint);
    if (m.outcome == IdOutcome::kMatched) d.led_id = m.led_id;
  }
  // One LED cannot be two discs of one frame: refuse both rather than guess.
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (!detections[i].led_id) continue;
    bool duplicate = false;
    for (std::size_t j = i + 1; j < detections.size(); ++j) {
      if (detections[j].led_id == detections[i].led_id) {
        detections[j].led_id.reset();
        duplicate = true;
      }
    }
    if (duplicate) detections[i].led_id.reset();
  }
}

}  // namespace vlp
