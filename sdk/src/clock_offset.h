#pragma once
// The offset between the server's clock and the robot's, NTP-style from the
// four stamps of a Ping/Pong: t0 robot send, t1 server receive, t2 server
// send, t3 robot receive. offset = ((t1 - t0) + (t2 - t3)) / 2 is exact when
// the two legs take equally long, and its error is at most half the round
// trip, so the estimate is the sample with the shortest round trip among
// the recent ones (NTP's clock filter). Not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace vlp::sdk::internal {

// Recent samples considered; older ones age out so a drifting clock is followed.
inline constexpr std::size_t kClockOffsetSamples = 8;

struct ClockOffsetSample {
  std::int64_t offset_ns = 0;      // server clock minus robot clock
  std::int64_t round_trip_ns = 0;  // network time, the server's hold excluded
};

class ClockOffsetEstimator {
 public:
  // False (and ignored) for stamps that cannot be right: a negative round trip.
  bool add(std::int64_t t0_ns, std::int64_t t1_ns, std::int64_t t2_ns, std::int64_t t3_ns);
  std::optional<ClockOffsetSample> estimate() const;
  void clear() { count_ = 0; next_ = 0; }

 private:
  std::array<ClockOffsetSample, kClockOffsetSamples> samples_{};
  std::size_t count_ = 0;
  std::size_t next_ = 0;
};

}  // namespace vlp::sdk::internal
