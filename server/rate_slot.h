#pragma once
// One robot's per-robot rate limit, shared by the live feed
// (position_feed.h, which states the rule) and MQTT (mqtt_outbox.h): at
// most one position per slot of 1/rate_hz, the slots following on from the
// first position used, a new grid after a whole slot went by unused.
//
// Thread safety: a plain value; its owner serialises access.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>

namespace vlp::server {

// 1/rate_hz, rate_hz clamped to [min_hz, max_hz] (the configuration checks
// it; the clamp keeps a hub built without it finite).
inline std::chrono::nanoseconds rate_interval(double rate_hz, double min_hz, double max_hz) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / std::clamp(rate_hz, min_hz, max_hz)));
}

class RateSlot {
 public:
  // Whether a position at `now` may go out (its slot has begun).
  bool open(std::chrono::nanoseconds now) const { return !next_ || now >= *next_; }
  // A position went out at `now`: the next slot follows this one, unless a
  // whole slot went by unused.
  void use(std::chrono::nanoseconds now, std::chrono::nanoseconds interval) {
    next_ = !next_ || now >= *next_ + interval ? now + interval : *next_ + interval;
  }

 private:
  std::optional<std::chrono::nanoseconds> next_;  // when the next position may go out
};

}  // namespace vlp::server
