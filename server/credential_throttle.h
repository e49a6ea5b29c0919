#pragma once
// Wrong credentials slow down, per connection and per source address, so
// that guessing a token is slow and reconnecting does not reset the count.
//
//   - Each wrong credential (Hello credentials, AdminRequest token) is
//     answered only after a delay that doubles with the failures so far,
//     counted as the larger of the connection's and its address's:
//     first_delay_ms, 2x, 4x ... up to max_delay_ms. The session does not
//     read meanwhile, and the connection closes after
//     kMaxCredentialFailuresPerConnection (handshake_budget.h).
//   - Each address keeps a failure count that forgets one failure every
//     forget_interval_ms. At max_failures_per_address, credentials from the
//     address are refused without being checked until it has forgotten one,
//     and the refusal says when to try again.
//
// Why: one connection tried 2,000 admin tokens in 1.1 s. With the defaults
// an address gets at most max_failures_per_address guesses at once and one
// per forget_interval_ms (10 s) after that, whatever the number of
// connections. Sessions already admitted are not affected; a robot sharing
// an address (NAT) with a guesser is refused new sessions while the
// address is locked out, which the log line names.
//
// Memory is bounded: at most kMaxThrottledAddresses addresses are kept;
// when full, those that have forgotten everything go first, then the one
// that failed longest ago.
//
// Thread safety: all members may be called from any thread (a mutex).

#include <chrono>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "server/server_config.h"

namespace vlp::server {

inline constexpr std::size_t kMaxThrottledAddresses = 4096;

class CredentialThrottle {
 public:
  using Clock = std::chrono::steady_clock;

  explicit CredentialThrottle(CredentialThrottleLimits limits) : limits_(limits) {}

  struct Lockout {
    Clock::duration wait{};  // until the address may try again
    bool first = false;      // the first refusal of this lockout: worth a log line
  };
  // Before a credential from `address` is checked: nullopt to check it, or
  // the lockout (a guesser reconnects thousands of times a second; only
  // the first refusal of each lockout is logged).
  std::optional<Lockout> locked_out(const std::string& address, Clock::time_point now);
  // A credential from `address` was wrong, the connection's
  // `connection_failures`th: how long to wait before the reply.
  Clock::duration failed(const std::string& address, int connection_failures, Clock::time_point now);

  // The address's failures not yet forgotten (for tests and logs).
  double failures(const std::string& address, Clock::time_point now);
  std::size_t tracked_addresses() const;

  // first_delay doubled per failure after the first, capped at max_delay.
  static Clock::duration delay_after(int failures, const CredentialThrottleLimits& limits);

 private:
  struct Entry {
    double failures = 0.0;  // as of `updated`
    Clock::time_point updated;
    bool lockout_reported = false;
  };
  double decayed(const Entry& entry, Clock::time_point now) const;
  void make_room(Clock::time_point now);

  CredentialThrottleLimits limits_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;  // guarded by mutex_
};

}  // namespace vlp::server
