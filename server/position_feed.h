#pragma once
// The live feed's hub (docs/protocol.md "Live feed"): what robots answer
// is published into it where answers are sent (wire_answers.h), sessions'
// joins and leaves where the robot board opens and closes their tracks
// (session.cpp), map versions from the map registry's catalogue (the feed
// ticker, feed_session.h); it fans each message out to the subscribers of
// its building. No socket here: feed_session.h writes what a subscription
// holds, and tests drive the hub with their own clock.
//
// What keeps a robot's positioning free of the feed:
//   - with no subscriber anywhere, publishing is one atomic load;
//   - a message is encoded once, under the hub's mutex (so that a robot's
//     messages stay in order), and shared by every subscriber's queue;
//   - each subscriber's queue is bounded (FeedLimits: messages and bytes);
//     a subscriber whose queue is full is dropped on the spot (its queue
//     freed, reason kSlow), never waited for.
//
// Rate limit, per robot (not per subscriber: one encoding for all): at most
// one position per slot of 1/rate_hz, the slots following on from the
// robot's first position (so a robot answered faster than rate_hz is sent
// at rate_hz on average, not at a rate the ticker's granularity lowers; a
// robot that pauses for a slot or more starts a new grid). A position that
// comes inside a slot already used becomes the robot's pending one (a newer
// one replaces it) and is sent when the next slot begins: by the robot's
// next position or by flush_due (the feed ticker calls it every
// kFeedTickInterval), so the newest position is never held back much longer
// than a slot, and a robot that stops is shown where it stopped. A
// session's leave sends its pending position first.
//
// Thread safety: all members of both classes are safe to call concurrently.
// FeedSubscription::set_wake's callback is called by whoever calls
// PositionFeed::wake_ready (the HTTP thread) and nowhere else.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/feed_messages.h"
#include "server/map_source.h"
#include "server/metrics.h"
#include "server/rate_slot.h"
#include "server/robot_board.h"

namespace vlp::server {

// A dashboard or two per building, a few operators; each holds a socket
// and up to kMaxFeedQueuedBytes.
inline constexpr std::size_t kMaxFeedSubscribers = 64;
// Seconds of a busy building at 10 Hz per robot; a subscriber this far
// behind is not catching up.
inline constexpr std::size_t kMaxFeedQueuedMessages = 256;
inline constexpr std::size_t kMaxFeedQueuedBytes = 1 << 20;
inline constexpr double kDefaultFeedRateHz = 10.0;
inline constexpr double kMinFeedRateHz = 0.1;
inline constexpr double kMaxFeedRateHz = 100.0;
// How often pending positions are sent and subscribers woken.
inline constexpr std::chrono::milliseconds kFeedTickInterval{10};

// Why the server closed a subscriber; indexes kFeedDropReasonLabels (metrics.h).
enum class FeedDropReason { kSlow = 0, kTimeout = 1, kClientMessage = 2 };

struct FeedLimits {
  double rate_hz = kDefaultFeedRateHz;
  std::size_t max_subscribers = kMaxFeedSubscribers;
  std::size_t max_queued_messages = kMaxFeedQueuedMessages;
  std::size_t max_queued_bytes = kMaxFeedQueuedBytes;
};

using FeedMessage = std::shared_ptr<const std::string>;

class FeedSubscription {
 public:
  FeedSubscription(std::uint64_t id, std::string building, std::size_t max_messages, std::size_t max_bytes);

  std::uint64_t id() const { return id_; }
  const std::string& building() const { return building_; }

  // The socket side: everything queued, oldest first (empty if nothing).
  std::vector<FeedMessage> take();
  // Why the hub dropped it (its queue was full); nullopt while it is not.
  std::optional<std::string> dropped() const;
  // Called by PositionFeed::wake_ready when messages wait or it was dropped.
  void set_wake(std::function<void()> wake);

  // The hub side. kFull: this message did not fit; the subscription is now
  // dropped, its queue freed, and takes nothing more (kClosed after).
  enum class Offer { kQueued, kFull, kClosed };
  Offer offer(const FeedMessage& message);
  bool ready() const;  // messages wait, or dropped and not yet woken for it
  void wake();

 private:
  const std::uint64_t id_;
  const std::string building_;
  const std::size_t max_messages_;
  const std::size_t max_bytes_;
  mutable std::mutex mutex_;
  std::deque<FeedMessage> queue_;      // guarded by mutex_
  std::size_t bytes_ = 0;              // guarded by mutex_
  std::optional<std::string> dropped_;  // guarded by mutex_
  bool drop_woken_ = false;             // guarded by mutex_
  std::function<void()> wake_;          // guarded by mutex_
};

class PositionFeed {
 public:
  // `metrics` (may be null): vlp_feed_subscribers, vlp_feed_messages_total,
  // vlp_feed_subscribers_dropped_total{reason="slow"}.
  explicit PositionFeed(FeedLimits limits, Metrics* metrics = nullptr);

  // A new subscriber of `building`, with `first` (the snapshot) queued
  // before anything else; nullptr with `refusal` set at max_subscribers.
  std::shared_ptr<FeedSubscription> subscribe(const std::string& building, std::string first, std::string& refusal);
  void unsubscribe(const std::shared_ptr<FeedSubscription>& subscription);
  std::size_t subscribers() const;

  // Publishers; `now` is a steady clock (the rate limit's), the stamps in
  // the messages are the server's CLOCK_REALTIME.
  void position(const FeedRobot& robot, const LatestPosition& position, std::chrono::nanoseconds now);
  void session_joined(const FeedRobot& robot, std::int64_t connected_unix_ns);
  void session_left(const FeedRobot& robot, std::int64_t left_unix_ns);
  // Sends a map_version message for each building whose version differs
  // from the previous call's (0 for a map that is gone); the first call only
  // learns the versions.
  void maps_seen(const std::vector<MapVersionInfo>& catalogue);

  // Sends the pending positions whose interval has ended.
  void flush_due(std::chrono::nanoseconds now);
  // Wakes the subscriptions with messages waiting or newly dropped.
  void wake_ready();

 private:
  struct Pending {
    FeedRobot robot;
    LatestPosition position;
  };
  struct RobotRate {
    RateSlot slot;
    std::optional<Pending> pending;
  };
  struct Building {
    std::vector<std::shared_ptr<FeedSubscription>> subscribers;
    std::map<std::string, RobotRate> robots;  // by robot id
  };

  // Under mutex_.
  void fan_out(Building& building, const std::string& encoded);
  void send_position(Building& building, RobotRate& rate, const Pending& pending, std::chrono::nanoseconds now);
  void publish(const std::string& building, const std::string& encoded);

  const FeedLimits limits_;
  const std::chrono::nanoseconds interval_;
  Metrics* const metrics_;
  std::atomic<std::size_t> subscriber_count_{0};  // read without the lock by publishers
  mutable std::mutex mutex_;
  std::map<std::string, Building> buildings_;  // guarded by mutex_; only buildings with subscribers
  std::uint64_t next_id_ = 1;                  // guarded by mutex_
  std::optional<std::map<std::string, std::uint64_t>> map_versions_;  // guarded by mutex_
};

}  // namespace vlp::server
