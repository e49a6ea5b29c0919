#include "server/position_feed.h"

#include <algorithm>

namespace vlp::server {

FeedSubscription::FeedSubscription(std::uint64_t id, std::string building, std::size_t max_messages,
                                   std::size_t max_bytes)
    : id_(id), building_(std::move(building)), max_messages_(max_messages), max_bytes_(max_bytes) {}

std::vector<FeedMessage> FeedSubscription::take() {
  std::lock_guard lock(mutex_);
  std::vector<FeedMessage> out(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
  queue_.clear();
  bytes_ = 0;
  return out;
}

std::optional<std::string> FeedSubscription::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

void FeedSubscription::set_wake(std::function<void()> wake) {
  std::lock_guard lock(mutex_);
  wake_ = std::move(wake);
}

FeedSubscription::Offer FeedSubscription::offer(const FeedMessage& message) {
  std::lock_guard lock(mutex_);
  if (dropped_) return Offer::kClosed;
  if (queue_.size() + 1 > max_messages_ || bytes_ + message->size() > max_bytes_) {
    dropped_ = "too slow: " + std::to_string(queue_.size()) + " messages (" + std::to_string(bytes_) +
               " bytes) were waiting, the limit is " + std::to_string(max_messages_) + " messages or " +
               std::to_string(max_bytes_) + " bytes";
    queue_.clear();
    bytes_ = 0;
    return Offer::kFull;
  }
  queue_.push_back(message);
  bytes_ += message->size();
  return Offer::kQueued;
}

bool FeedSubscription::ready() const {
  std::lock_guard lock(mutex_);
  return !queue_.empty() || (dropped_ && !drop_woken_);
}

void FeedSubscription::wake() {
  std::function<void()> wake;
  {
    std::lock_guard lock(mutex_);
    if (dropped_) drop_woken_ = true;
    wake = wake_;
  }
  // Outside the lock: the socket side may take() from within.
  if (wake) wake();
}

PositionFeed::PositionFeed(FeedLimits limits, Metrics* metrics)
    : limits_(limits),
      interval_(rate_interval(limits.rate_hz, kMinFeedRateHz, kMaxFeedRateHz)),
      metrics_(metrics) {}

std::shared_ptr<FeedSubscription> PositionFeed::subscribe(const std::string& building, std::string first,
                                                          std::string& refusal) {
  std::lock_guard lock(mutex_);
  if (subscriber_count_.load() >= limits_.max_subscribers) {
    refusal = "the feed has " + std::to_string(limits_.max_subscribers) +
              " subscribers, its limit (kMaxFeedSubscribers); try again later";
    return nullptr;
  }
  auto subscription = std::make_shared<FeedSubscription>(next_id_++, building, limits_.max_queued_messages,
                                                         limits_.max_queued_bytes);
  subscription->offer(std::make_shared<const std::string>(std::move(first)));
  buildings_[building].subscribers.push_back(subscription);
  subscriber_count_.fetch_add(1);
  if (metrics_) metrics_->feed_subscribers.fetch_add(1, std::memory_order_relaxed);
  return subscription;
}

void PositionFeed::unsubscribe(const std::shared_ptr<FeedSubscription>& subscription) {
  std::lock_guard lock(mutex_);
  const auto it = buildings_.find(subscription->building());
  if (it == buildings_.end()) return;
  auto& list = it->second.subscribers;
  const auto found = std::find(list.begin(), list.end(), subscription);
  if (found == list.end()) return;
  list.erase(found);
  // The building's rate state goes with its last subscriber: nobody reads it.
  if (list.empty()) buildings_.erase(it);
  subscriber_count_.fetch_sub(1);
  if (metrics_) metrics_->feed_subscribers.fetch_sub(1, std::memory_order_relaxed);
}

std::size_t PositionFeed::subscribers() const { return subscriber_count_.load(); }

void PositionFeed::fan_out(Building& building, const std::string& encoded) {
  const FeedMessage message = std::make_shared<const std::string>(encoded);
  for (const std::shared_ptr<FeedSubscription>& s : building.subscribers) {
    switch (s->offer(message)) {
      case FeedSubscription::Offer::kQueued:
        if (metrics_) metrics_->feed_messages.fetch_add(1, std::memory_order_relaxed);
        break;
      case FeedSubscription::Offer::kFull:
        if (metrics_) {
          metrics_->feed_dropped_by_reason[static_cast<std::size_t>(FeedDropReason::kSlow)].fetch_add(
              1, std::memory_order_relaxed);
        }
        break;
      case FeedSubscription::Offer::kClosed: break;
    }
  }
}

void PositionFeed::send_position(Building& building, RobotRate& rate, const Pending& pending,
                                 std::chrono::nanoseconds now) {
  fan_out(building, feed_position_json(pending.robot, pending.position));
  rate.slot.use(now, interval_);
  rate.pending.reset();
}

void PositionFeed::publish(const std::string& building, const std::string& encoded) {
  if (subscriber_count_.load(std::memory_order_relaxed) == 0) return;
  std::lock_guard lock(mutex_);
  const auto it = buildings_.find(building);
  if (it != buildings_.end()) fan_out(it->second, encoded);
}

void PositionFeed::position(const FeedRobot& robot, const LatestPosition& position, std::chrono::nanoseconds now) {
  // The common case, with nobody watching: no lock, no encoding.
  if (subscriber_count_.load(std::memory_order_relaxed) == 0) return;
  std::lock_guard lock(mutex_);
  const auto it = buildings_.find(robot.building);
  if (it == buildings_.end()) return;
  RobotRate& rate = it->second.robots[robot.robot_id];
  Pending next{robot, position};
  if (rate.slot.open(now)) {
    send_position(it->second, rate, next, now);
  } else {
    rate.pending = std::move(next);  // the newest waits for the interval's end
  }
}

void PositionFeed::flush_due(std::chrono::nanoseconds now) {
  if (subscriber_count_.load(std::memory_order_relaxed) == 0) return;
  std::lock_guard lock(mutex_);
  for (auto& [name, building] : buildings_) {
    for (auto& [robot_id, rate] : building.robots) {
      if (rate.pending && rate.slot.open(now)) {
        const Pending pending = *rate.pending;
        send_position(building, rate, pending, now);
      }
    }
  }
}

void PositionFeed::session_joined(const FeedRobot& robot, std::int64_t connected_unix_ns) {
  if (subscriber_count_.load(std::memory_order_relaxed) == 0) return;
  publish(robot.building, feed_session_joined_json(robot, connected_unix_ns));
}

void PositionFeed::session_left(const FeedRobot& robot, std::int64_t left_unix_ns) {
  if (subscriber_count_.load(std::memory_order_relaxed) == 0) return;
  std::lock_guard lock(mutex_);
  const auto it = buildings_.find(robot.building);
  if (it == buildings_.end()) return;
  Building& building = it->second;
  const auto rate = building.robots.find(robot.robot_id);
  if (rate != building.robots.end()) {
    // Its last position first, whatever the interval: it is where the robot stopped.
    if (rate->second.pending && rate->second.pending->robot.session_id == robot.session_id) {
      fan_out(building, feed_position_json(rate->second.pending->robot, rate->second.pending->position));
    }
    building.robots.erase(rate);
  }
  fan_out(building, feed_session_left_json(robot, left_unix_ns));
}

void PositionFeed::maps_seen(const std::vector<MapVersionInfo>& catalogue) {
  std::map<std::string, std::uint64_t> now;
  for (const MapVersionInfo& info : catalogue) now[info.building] = info.version;
  std::lock_guard lock(mutex_);
  if (map_versions_) {
    for (auto& [name, building] : buildings_) {
      const auto before = map_versions_->find(name);
      const auto after = now.find(name);
      const std::uint64_t was = before == map_versions_->end() ? 0 : before->second;
      const std::uint64_t is = after == now.end() ? 0 : after->second;
      if (was != is) fan_out(building, feed_map_version_json(name, is));
    }
  }
  map_versions_ = std::move(now);
}

void PositionFeed::wake_ready() {
  std::vector<std::shared_ptr<FeedSubscription>> ready;
  {
    std::lock_guard lock(mutex_);
    for (auto& [name, building] : buildings_) {
      for (const auto& s : building.subscribers) {
        if (s->ready()) ready.push_back(s);
      }
    }
  }
  for (const auto& s : ready) s->wake();
}

}  // namespace vlp::server
