#include "sdk/src/clock_offset.h"

namespace vlp::sdk::internal {

bool ClockOffsetEstimator::add(std::int64_t t0_ns, std::int64_t t1_ns, std::int64_t t2_ns,
                               std::int64_t t3_ns) {
  const std::int64_t round_trip_ns = (t3_ns - t0_ns) - (t2_ns - t1_ns);
  if (round_trip_ns < 0 || t2_ns < t1_ns || t3_ns < t0_ns) return false;
  // (a + b) / 2 without forming a + b, which may overflow for clocks far
  // apart; the remainders put back the half each halving dropped.
  const std::int64_t a = t1_ns - t0_ns;
  const std::int64_t b = t2_ns - t3_ns;
  const std::int64_t offset_ns = a / 2 + b / 2 + (a % 2 + b % 2) / 2;
  samples_[next_] = ClockOffsetSample{offset_ns, round_trip_ns};
  next_ = (next_ + 1) % samples_.size();
  if (count_ < samples_.size()) ++count_;
  return true;
}

std::optional<ClockOffsetSample> ClockOffsetEstimator::estimate() const {
  if (count_ == 0) return std::nullopt;
  ClockOffsetSample best = samples_[0];
  for (std::size_t i = 1; i < count_; ++i) {
    if (samples_[i].round_trip_ns < best.round_trip_ns) best = samples_[i];
  }
  return best;
}

}  // namespace vlp::sdk::internal
