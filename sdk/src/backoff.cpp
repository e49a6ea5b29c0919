#include "sdk/src/backoff.h"

#include <algorithm>

namespace vlp::sdk::internal {

namespace {
// 2^30 * min overflows nothing and exceeds any sane max; stop doubling there.
constexpr std::uint32_t kMaxDoublings = 30;
}  // namespace

Backoff::Backoff(std::chrono::milliseconds min, std::chrono::milliseconds max, std::uint64_t seed)
    : min_(std::max(min, std::chrono::milliseconds(1))), max_(std::max(max, min_)), random_(seed) {}

std::chrono::milliseconds Backoff::ceiling() const {
  const std::uint32_t doublings = std::min(failures_, kMaxDoublings);
  const std::int64_t max_ms = max_.count();
  std::int64_t ceiling_ms = min_.count();
  for (std::uint32_t i = 0; i < doublings && ceiling_ms < max_ms; ++i) ceiling_ms *= 2;
  ceiling_ms = std::min(ceiling_ms, max_ms);
  if (restart_waits_left_ > 0) ceiling_ms = std::min(ceiling_ms, restart_cap_.count());
  return std::chrono::milliseconds(ceiling_ms);
}

std::chrono::milliseconds Backoff::next() {
  const std::int64_t ceiling_ms = ceiling().count();
  std::uniform_int_distribution<std::int64_t> draw(ceiling_ms / 2, ceiling_ms);
  if (failures_ < kMaxDoublings) ++failures_;
  if (restart_waits_left_ > 0) --restart_waits_left_;
  return std::chrono::milliseconds(draw(random_));
}

}  // namespace vlp::sdk::internal
