#pragma once
// Decoded frequency -> LED id, refusing anything ambiguous: a wrong ID puts
// the robot metres away, a missing one only costs a fix.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/detection.h"
#include "core/led_map.h"

namespace vlp {

struct IdentifierConfig {
  // A map LED matches when |f - f_led| <= max(tolerance_hz,
  // sigma_multiplier * frequency_sigma_hz), capped at max_tolerance_hz.
  // 20 Hz is half the map's minimum same-view separation (led_map.h).
  double tolerance_hz = 20.0;
  double sigma_multiplier = 3.0;
  double max_tolerance_hz = 60.0;
};

enum class IdOutcome {
  kMatched,
  kNoMatch,    // no LED within tolerance (or an invalid frequency)
  kAmbiguous,  // two or more within tolerance, not separated by the hint
};

const char* to_string(IdOutcome outcome);

struct IdMatch {
  IdOutcome outcome = IdOutcome::kNoMatch;
  std::uint32_t led_id = 0;  // valid when kMatched
  // f - f_led of the matched (or nearest) LED; infinite when there is none.
  double error_hz = 0.0;
};

// Where the robot was last known: LEDs farther than radius_m (horizontally)
// are not candidates, which separates reused frequencies of distant LEDs.
struct PositionHint {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
};

IdMatch identify(double frequency_hz, double frequency_sigma_hz, const LedMap& map,
                 const IdentifierConfig& config = {},
                 const std::optional<PositionHint>& hint = std::nullopt);

// Sets led_id on every kModulated detection that matches, and clears it on
// every other one (a non-modulated light never gets an id). Two detections
// of one frame that match the same LED both lose it: one of them is wrong.
void identify_all(std::vector<Detection>& detections, const LedMap& map,
                  const IdentifierConfig& config = {},
                  const std::optional<PositionHint>& hint = std::nullopt);

}  // namespace vlp
