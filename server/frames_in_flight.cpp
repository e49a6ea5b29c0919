#include "server/frames_in_flight.h"

namespace vlp::server {

FramesInFlight::Pushed FramesInFlight::push(QueuedFrame frame) {
  std::lock_guard lock(mutex_);
  Pushed out;
  if (stopped_) return out;
  out.accepted = true;
  out.evicted = queue_.push(std::move(frame));
  if (!drain_scheduled_) drain_scheduled_ = out.schedule_drain = true;
  return out;
}

std::optional<QueuedFrame> FramesInFlight::next_for_drain() {
  std::lock_guard lock(mutex_);
  std::optional<QueuedFrame> next = queue_.pop();
  if (!next) drain_scheduled_ = false;
  return next;
}

std::optional<QueuedFrame> FramesInFlight::pop() {
  std::lock_guard lock(mutex_);
  return queue_.pop();
}

void FramesInFlight::stop() {
  std::lock_guard lock(mutex_);
  stopped_ = true;
}

}  // namespace vlp::server
