#pragma once
// Robots' positions to an MQTT broker (docs/server.md "MQTT", the payload in
// docs/protocol.md "MQTT"): fed where answers are sent (wire_answers.h),
// like the live feed, and published on a thread of its own through
// libmosquitto, on <topic_prefix>/<building>/<robot>/pose (mqtt_topic.h) as
// the feed's position message (feed_messages.h).
//
// Never slows positioning: positioning only offers to the outbox
// (mqtt_outbox.h: a rate limit and a bounded queue). The publisher's thread
// encodes, publishes, runs the connection (libmosquitto's own loop, not its
// thread: so that every error, a name that does not resolve or a TLS
// failure too, is retried rather than ending the loop) and reconnects with
// back-off, 1 s doubling to reconnect_max_s, each attempt on a fresh
// client (whatever the last connection held is dropped with it). While
// there is no connection, positions are dropped and counted (QoS 0's
// "at most once"; a position from before an outage is stale after it). An
// outage is logged once when it begins and once when it ends, not per
// attempt. What libmosquitto holds is bounded too: at most
// kMaxMqttInFlight messages not yet written (QoS 0) or not yet
// acknowledged (QoS 1); beyond that positions wait in the outbox.
//
// Connecting (name lookup, TCP, TLS) blocks the publisher's thread; a
// broker that drops packets can hold it for the kernel's connect timeout.
// Shutdown waits for the thread at most kMqttStopTimeout, then leaves it to
// end on its own: it holds only what it shares with nobody but the
// metrics' MqttCounters.
//
// Thread safety: position and session_left are safe from any thread.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>

#include "core/expected.h"
#include "server/feed_messages.h"
#include "server/metrics.h"
#include "server/mqtt_settings.h"
#include "server/robot_board.h"

namespace vlp::server {

// Enough to keep a socket busy at 300 robots x 10 Hz (~1.2 KiB each).
inline constexpr std::size_t kMaxMqttInFlight = 256;
inline constexpr std::chrono::seconds kMqttFirstReconnectDelay{1};
// The broker accepted the TCP connection but says nothing.
inline constexpr std::chrono::seconds kMqttConnackTimeout{10};
// How long the thread sleeps in the connection's poll: the most a position
// waits in the outbox once its slot began.
inline constexpr std::chrono::milliseconds kMqttTickInterval{10};
inline constexpr std::chrono::seconds kMqttStopTimeout{2};

// The password file (1..kMaxMqttPasswordBytes, one line) and the CA file
// can be read; main checks them with the configuration (exit 2).
Status check_mqtt_files(const MqttSettings& settings);

class MqttPublisher {
 public:
  // Checks what can be checked before connecting (the password file, the
  // CA file) and starts the thread, which connects in the background: a
  // broker that is down at start is retried, not an error.
  static Expected<std::unique_ptr<MqttPublisher>> start(const MqttSettings& settings,
                                                        std::shared_ptr<MqttCounters> counters);
  ~MqttPublisher();
  MqttPublisher(const MqttPublisher&) = delete;
  MqttPublisher& operator=(const MqttPublisher&) = delete;

  // `now` is a steady clock (the rate limit's).
  void position(const FeedRobot& robot, const LatestPosition& position, std::chrono::nanoseconds now);
  void session_left(std::uint64_t session_id);

  struct Shared;  // what the thread holds (mqtt_publisher.cpp)

 private:
  explicit MqttPublisher(std::shared_ptr<Shared> shared);

  std::shared_ptr<Shared> shared_;
  std::thread thread_;
};

}  // namespace vlp::server
