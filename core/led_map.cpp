#include "core/led_map.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace vlp {
namespace {

std::string str(double v) { return std::to_string(v); }
std::string led_name(const Led& led) { return "LED " + std::to_string(led.id); }

Status validate_led(const Led& led) {
  if (!std::isfinite(led.frequency_hz) || led.frequency_hz < kMinLedFrequencyHz ||
      led.frequency_hz > kMaxLedFrequencyHz) {
    return make_error(ErrorCode::kInvalidArgument, led_name(led) + " frequency_hz " + str(led.frequency_hz) +
                                                       " outside " + str(kMinLedFrequencyHz) + ".." +
                                                       str(kMaxLedFrequencyHz));
  }
  static constexpr const char* kAxes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const double c = led.position_m[i];
    if (!std::isfinite(c) || std::abs(c) > kMaxMapCoordinateM) {
      return make_error(ErrorCode::kInvalidArgument, led_name(led) + " " + kAxes[i] + " " + str(c) +
                                                         " m is not finite or beyond +-" + str(kMaxMapCoordinateM));
    }
  }
  if (!std::isfinite(led.diameter_m) || led.diameter_m < kMinLedDiameterM || led.diameter_m > kMaxLedDiameterM) {
    return make_error(ErrorCode::kInvalidArgument, led_name(led) + " diameter_m " + str(led.diameter_m) +
                                                       " outside " + str(kMinLedDiameterM) + ".." +
                                                       str(kMaxLedDiameterM));
  }
  return Status::Ok();
}

}  // namespace

const Led* LedMap::find(std::uint32_t id) const {
  // Linear: maps are validated and indexed once by whoever looks LEDs up per
  // frame (the identifier); this is for the occasional lookup.
  const auto it = std::find_if(leds.begin(), leds.end(), [id](const Led& led) { return led.id == id; });
  return it == leds.end() ? nullptr : &*it;
}

Status validate(const LedMap& map, const MapValidationOptions& options) {
  if (!std::isfinite(options.same_view_distance_m) || options.same_view_distance_m < 0.0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "same_view_distance_m " + str(options.same_view_distance_m) + " is not a distance");
  }
  if (!std::isfinite(options.min_frequency_separation_hz) || options.min_frequency_separation_hz < 0.0) {
    return make_error(ErrorCode::kInvalidArgument, "min_frequency_separation_hz " +
                                                       str(options.min_frequency_separation_hz) +
                                                       " is not a frequency gap");
  }
  if (map.leds.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "map of building '" + map.building + "' has no LEDs");
  }
  if (map.leds.size() > kMaxLedsPerMap) {
    return make_error(ErrorCode::kLimitExceeded, "map has " + std::to_string(map.leds.size()) +
                                                     " LEDs, more than " + std::to_string(kMaxLedsPerMap));
  }
  for (const Led& led : map.leds) {
    if (Status s = validate_led(led); !s.ok()) return s;
  }

  std::vector<std::size_t> order(map.leds.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return map.leds[a].id < map.leds[b].id; });
  for (std::size_t i = 1; i < order.size(); ++i) {
    if (map.leds[order[i]].id == map.leds[order[i - 1]].id) {
      return make_error(ErrorCode::kInvalidArgument,
                        "LED id " + std::to_string(map.leds[order[i]].id) + " appears more than once (entries " +
                            std::to_string(order[i - 1]) + " and " + std::to_string(order[i]) + ")");
    }
  }

  // Sweep along x: only LEDs within same_view_distance_m in x can be within it
  // horizontally, which keeps a large building's check near-linear.
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return map.leds[a].position_m.x() < map.leds[b].position_m.x(); });
  const double d = options.same_view_distance_m;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Led& a = map.leds[order[i]];
    for (std::size_t j = i + 1; j < order.size(); ++j) {
      const Led& b = map.leds[order[j]];
      if (b.position_m.x() - a.position_m.x() >= d) break;
      const double horizontal_m = (b.position_m.head<2>() - a.position_m.head<2>()).norm();
      if (horizontal_m >= d) continue;
      const double gap_hz = std::abs(b.frequency_hz - a.frequency_hz);
      if (gap_hz < options.min_frequency_separation_hz) {
        return make_error(ErrorCode::kInvalidArgument,
                          led_name(a) + " (" + str(a.frequency_hz) + " Hz) and " + led_name(b) + " (" +
                              str(b.frequency_hz) + " Hz) are " + str(horizontal_m) +
                              " m apart, within one view, but their frequencies differ by only " + str(gap_hz) +
                              " Hz (minimum " + str(options.min_frequency_separation_hz) + " Hz)");
      }
    }
  }
  return Status::Ok();
}

}  // namespace vlp
