#pragma once
// A building's LED map: which frequency each LED blinks at and where its
// disc's centre hangs in the map frame. The disc faces straight down.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/expected.h"

namespace vlp {

inline constexpr std::size_t kMaxLedsPerMap = 100000;
inline constexpr double kMinLedFrequencyHz = 50.0;
inline constexpr double kMaxLedFrequencyHz = 50000.0;
inline constexpr double kMinLedDiameterM = 0.005;
inline constexpr double kMaxLedDiameterM = 5.0;
inline constexpr double kMaxMapCoordinateM = 1e5;

struct Led {
  std::uint32_t id = 0;
  double frequency_hz = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // disc centre, map frame
  double diameter_m = 0.0;
};

struct LedMap {
  std::string building;
  std::vector<Led> leds;

  const Led* find(std::uint32_t id) const;
};

struct MapValidationOptions {
  // Two LEDs closer than this horizontally count as "within one camera
  // view"; within that distance their frequencies must differ by at least
  // min_frequency_separation_hz, or the decoder could not tell them apart.
  double same_view_distance_m = 6.0;
  double min_frequency_separation_hz = 40.0;
};

// Non-empty, unique ids, finite coordinates and sizes within the limits
// above, and no two LEDs in one view with frequencies too close to tell
// apart. The message names the offending LED ids and values.
Status validate(const LedMap& map, const MapValidationOptions& options = {});

}  // namespace vlp
