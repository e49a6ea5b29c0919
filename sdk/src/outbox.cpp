#include "sdk/src/outbox.h"

namespace vlp::sdk::internal {

bool Outbox::push(OutgoingMessage message) {
  message.queued_at = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  DropOldestQueue<OutgoingMessage>& lane = message.lane == OutboxLane::kFrames ? frames_ : samples_;
  const bool was_empty = lane.empty();
  lane.push(std::move(message));
  return was_empty;
}

OutboxState Outbox::state() const {
  std::lock_guard lock(mutex_);
  OutboxState state{samples_.size(), frames_.size(), {}, 0};
  if (!samples_.empty()) {
    state.oldest_sample_queued_at = samples_.front().queued_at;
    state.newest_sample_t_ns = samples_.back().t_ns;
  }
  return state;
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
