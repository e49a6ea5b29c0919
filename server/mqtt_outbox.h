#pragma once
// Between positioning and the MQTT publisher's thread (mqtt_publisher.h):
// the per-robot rate limit (rate_slot.h, the live feed's rule) and a
// bounded queue of the positions due to go out.
//
// What keeps positioning free of MQTT: a worker that answered a robot
// takes this mutex for a hash lookup and a push, nothing more; it never
// encodes, never touches a socket and never waits for the publisher. The
// queue holds at most max_queued positions; a position that finds it full
// evicts the oldest (the most out of date), counted as
// vlp_mqtt_dropped_total{reason="queue_full"}.
//
// Rate state is per session (its id), dropped when the session leaves, so
// that it is bounded by the sessions open.
//
// Thread safety: all members are safe to call concurrently.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

#include "core/drop_oldest_queue.h"
#include "server/feed_messages.h"
#include "server/metrics.h"
#include "server/rate_slot.h"
#include "server/robot_board.h"

namespace vlp::server {

// Indexes kMqttDropReasonLabels (metrics.h).
enum class MqttDropReason { kQueueFull = 0, kDisconnected = 1, kPublishError = 2 };

// A second and more of 300 robots at 10 Hz: the publisher is behind by
// more than a broker's hiccup, and older positions are not worth sending.
inline constexpr std::size_t kMaxMqttQueuedPositions = 4096;

struct MqttPosition {
  FeedRobot robot;
  LatestPosition position;
};

void count_mqtt_drops(MqttCounters& counters, MqttDropReason reason, std::uint64_t n);

class MqttOutbox {
 public:
  // rate_hz is clamped to the feed's range (kMinFeedRateHz..kMaxFeedRateHz).
  MqttOutbox(double rate_hz, std::size_t max_queued, std::shared_ptr<MqttCounters> counters);

  // Positioning's side; `now` is a steady clock (the rate limit's).
  void position(const FeedRobot& robot, const LatestPosition& position, std::chrono::nanoseconds now);
  // The session's pending position is queued (it is where the robot
  // stopped), and its rate state dropped.
  void session_left(std::uint64_t session_id);

  // The publisher's side: pending positions whose slot has begun join the
  // queue, then up to `max` are taken, oldest first.
  std::vector<MqttPosition> take(std::chrono::nanoseconds now, std::size_t max);
  std::size_t queued() const;

 private:
  struct RobotRate {
    RateSlot slot;
    std::optional<MqttPosition> pending;
  };

  // Under mutex_.
  void enqueue(MqttPosition position);

  const std::chrono::nanoseconds interval_;
  const std::shared_ptr<MqttCounters> counters_;
  mutable std::mutex mutex_;
  DropOldestQueue<MqttPosition> queue_;               // guarded by mutex_
  std::unordered_map<std::uint64_t, RobotRate> rates_;  // guarded by mutex_; by session id
};

}  // namespace vlp::server
