#include "server/credential_throttle.h"

#include <algorithm>
#include <cmath>

namespace vlp::server {

CredentialThrottle::Clock::duration CredentialThrottle::delay_after(int failures,
                                                                     const CredentialThrottleLimits& limits) {
  if (failures <= 0) return Clock::duration::zero();
  const auto max_delay = std::chrono::milliseconds(limits.max_delay_ms);
  auto delay = std::chrono::milliseconds(limits.first_delay_ms);
  // Doubling stops at the cap, so the shift never overflows.
  for (int i = 1; i < failures && delay < max_delay; ++i) delay *= 2;
  return std::min<Clock::duration>(delay, max_delay);
}

double CredentialThrottle::decayed(const Entry& entry, Clock::time_point now) const {
  const double elapsed_ms = std::chrono::duration<double, std::milli>(now - entry.updated).count();
  const double forgotten = std::max(0.0, elapsed_ms) / static_cast<double>(limits_.forget_interval_ms);
  return std::max(0.0, entry.failures - forgotten);
}

std::optional<CredentialThrottle::Lockout> CredentialThrottle::locked_out(const std::string& address,
                                                                          Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(address);
  if (it == entries_.end()) return std::nullopt;
  // Locked from the limit-th failure until one whole failure is forgotten.
  const double excess = decayed(it->second, now) - (static_cast<double>(limits_.max_failures_per_address) - 1.0);
  if (excess <= 0.0) {
    it->second.lockout_reported = false;
    return std::nullopt;
  }
  const auto wait = std::chrono::duration<double, std::milli>(excess * static_cast<double>(limits_.forget_interval_ms));
  Lockout lockout{std::chrono::duration_cast<Clock::duration>(wait), !it->second.lockout_reported};
  it->second.lockout_reported = true;
  return lockout;
}

CredentialThrottle::Clock::duration CredentialThrottle::failed(const std::string& address, int connection_failures,
                                                              Clock::time_point now) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(address);
  if (it == entries_.end()) {
    make_room(now);
    it = entries_.emplace(address, Entry{0.0, now, false}).first;
  }
  Entry& entry = it->second;
  entry.failures = decayed(entry, now) + 1.0;
  entry.updated = now;
  const int address_failures = static_cast<int>(std::ceil(entry.failures));
  return delay_after(std::max(connection_failures, address_failures), limits_);
}

double CredentialThrottle::failures(const std::string& address, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(address);
  return it == entries_.end() ? 0.0 : decayed(it->second, now);
}

std::size_t CredentialThrottle::tracked_addresses() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

void CredentialThrottle::make_room(Clock::time_point now) {
  if (entries_.size() < kMaxThrottledAddresses) return;
  std::erase_if(entries_, [&](const auto& kv) { return decayed(kv.second, now) <= 0.0; });
  if (entries_.size() < kMaxThrottledAddresses) return;
  const auto oldest = std::min_element(entries_.begin(), entries_.end(),
                                       [](const auto& a, const auto& b) { return a.second.updated < b.second.updated; });
  entries_.erase(oldest);
}

}  // namespace vlp::server
