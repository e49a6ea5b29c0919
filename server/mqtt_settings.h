#pragma once
// How the server publishes positions to an MQTT broker (docs/server.md
// "MQTT"): off unless enabled. Parsed and checked with the rest of the
// configuration (server_config.h); used by server/mqtt_publisher.h.
//
// Thread safety: a plain value.

#include <cstdint>
#include <string>

namespace vlp::server {

inline constexpr std::uint16_t kDefaultMqttPort = 1883;
// libmosquitto refuses keepalives under 5 s; an hour is longer than any
// broker's idle limit worth having.
inline constexpr std::uint32_t kMinMqttKeepaliveS = 5;
inline constexpr std::uint32_t kMaxMqttKeepaliveS = 3600;
inline constexpr std::uint32_t kMaxMqttReconnectDelayS = 300;
// MQTT 3.1.1 lets a broker refuse ids above 23 bytes; mosquitto takes
// more. Printable ASCII, as it ends up in the broker's logs.
inline constexpr std::size_t kMaxMqttClientIdBytes = 128;
inline constexpr std::size_t kMaxMqttTopicPrefixBytes = 256;
inline constexpr std::size_t kMaxMqttHostBytes = 253;  // a DNS name
inline constexpr std::size_t kMaxMqttUsernameBytes = 256;
inline constexpr std::size_t kMaxMqttPasswordBytes = 1024;

struct MqttSettings {
  bool enabled = false;
  std::string host = "127.0.0.1";
  std::uint16_t port = kDefaultMqttPort;
  // Empty: libmosquitto makes a random one per connection (two servers
  // with one id would keep disconnecting each other).
  std::string client_id;
  // 0 (at most once) or 1 (at least once, in flight bounded). Positions
  // go stale in a tenth of a second: QoS 2's handshakes buy nothing.
  std::uint32_t qos = 0;
  // Topics are <topic_prefix>/<building>/<robot>/pose (mqtt_topic.h).
  std::string topic_prefix = "vlp";
  std::uint32_t keepalive_s = 30;
  // Each robot's position at most this often (the feed's rate limit,
  // position_feed.h); kMinFeedRateHz..kMaxFeedRateHz.
  double rate_hz = 10.0;
  // Reconnection waits 1 s, then doubles up to this.
  std::uint32_t reconnect_max_s = 30;
  // Optional broker login; the password is read from a file at start, so
  // that it is in neither the config file (copied around more than a
  // secret should be) nor a command line.
  std::string username;
  std::string password_file;
  // Non-empty: TLS to the broker, its certificate checked against this CA (PEM).
  std::string ca_file;
};

}  // namespace vlp::server
