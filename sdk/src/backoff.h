#pragma once
// Reconnection waits: exponential, bounded and jittered. The ceiling
// doubles from `min` after each failed attempt up to `max`; each wait is
// drawn uniformly from [ceiling / 2, ceiling] ("equal jitter"), so a fleet
// that lost its server at the same instant spreads its reconnects out
// instead of hitting the restarted server in lockstep. Not thread-safe.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>

namespace vlp::sdk::internal {

class Backoff {
 public:
  // min > 0 and max >= min (validated by the client config); the seed makes
  // the schedule reproducible in tests.
  Backoff(std::chrono::milliseconds min, std::chrono::milliseconds max, std::uint64_t seed);

  // The wait before the next attempt; advances the schedule.
  std::chrono::milliseconds next();
  // The ceiling next() draws below, without advancing.
  std::chrono::milliseconds ceiling() const;
  // After a successful connection: start again from `min`.
  void reset() {
    failures_ = 0;
    restart_waits_left_ = 0;
  }
  // The server said it is shutting down, which is usually a restart: for
  // the next `waits` waits the ceiling is at most `cap`, so the robot is
  // back soon after the server listens again instead of up to `max` later;
  // then the schedule goes on as it would have (a server that stays down is
  // not hammered for long).
  void expect_restart(std::chrono::milliseconds cap, std::uint32_t waits) {
    restart_cap_ = std::max(cap, std::chrono::milliseconds(1));
    restart_waits_left_ = waits;
  }
  std::uint32_t failures() const { return failures_; }

 private:
  std::chrono::milliseconds min_;
  std::chrono::milliseconds max_;
  std::uint32_t failures_ = 0;
  std::chrono::milliseconds restart_cap_{0};
  std::uint32_t restart_waits_left_ = 0;
  std::mt19937_64 random_;
};

}  // namespace vlp::sdk::internal
