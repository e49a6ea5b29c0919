#include "server/mqtt_outbox.h"

#include <algorithm>

#include "server/position_feed.h"

namespace vlp::server {

void count_mqtt_drops(MqttCounters& counters, MqttDropReason reason, std::uint64_t n) {
  if (n > 0) counters.dropped_by_reason[static_cast<std::size_t>(reason)].fetch_add(n, std::memory_order_relaxed);
}

MqttOutbox::MqttOutbox(double rate_hz, std::size_t max_queued, std::shared_ptr<MqttCounters> counters)
    : interval_(rate_interval(rate_hz, kMinFeedRateHz, kMaxFeedRateHz)),
      counters_(std::move(counters)),
      queue_(max_queued) {}

void MqttOutbox::enqueue(MqttPosition position) {
  if (queue_.push(std::move(position))) count_mqtt_drops(*counters_, MqttDropReason::kQueueFull, 1);
}

void MqttOutbox::position(const FeedRobot& robot, const LatestPosition& position, std::chrono::nanoseconds now) {
  std::lock_guard lock(mutex_);
  RobotRate& rate = rates_[robot.session_id];
  if (rate.slot.open(now)) {
    rate.slot.use(now, interval_);
    rate.pending.reset();
    enqueue(MqttPosition{robot, position});
  } else {
    rate.pending = MqttPosition{robot, position};  // the newest waits for its slot
  }
}

void MqttOutbox::session_left(std::uint64_t session_id) {
  std::lock_guard lock(mutex_);
  const auto it = rates_.find(session_id);
  if (it == rates_.end()) return;
  if (it->second.pending) enqueue(std::move(*it->second.pending));
  rates_.erase(it);
}

std::vector<MqttPosition> MqttOutbox::take(std::chrono::nanoseconds now, std::size_t max) {
  std::lock_guard lock(mutex_);
  for (auto& [session_id, rate] : rates_) {
    if (rate.pending && rate.slot.open(now)) {
      rate.slot.use(now, interval_);
      enqueue(std::move(*rate.pending));
      rate.pending.reset();
    }
  }
  std::vector<MqttPosition> out;
  out.reserve(std::min(max, queue_.size()));
  while (out.size() < max) {
    std::optional<MqttPosition> next = queue_.pop();
    if (!next) break;
    out.push_back(std::move(*next));
  }
  return out;
}

std::size_t MqttOutbox::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

}  // namespace vlp::server
