#include "sdk/src/outbox.h"

namespace vlp::sdk::internal {

bool Outbox::push(OutgoingMessage message) {
  std::lock_guard lock(mutex_);
  const bool was_empty = samples_.empty() && frames_.empty();
  if (message.lane == OutboxLane::kFrames) {
    frames_.push(std::move(message));
  } else {
    samples_.push(std::move(message));
  }
  return was_empty;
}

std::optional<OutgoingMessage> Outbox::pop() {
  std::lock_guard lock(mutex_);
  if (auto sample = samples_.pop()) return sample;
  return frames_.pop();
}

void Outbox::clear_frames() {
  std::lock_guard lock(mutex_);
  frames_.clear();
}

OutboxCounts Outbox::counts() const {
  std::lock_guard lock(mutex_);
  return OutboxCounts{samples_.dropped(), frames_.dropped(), static_cast<std::uint32_t>(frames_.size()),
                      static_cast<std::uint32_t>(samples_.size())};
}

}  // namespace vlp::sdk::internal
