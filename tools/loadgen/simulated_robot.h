#pragma once
// One simulated robot on the load generator's single io_context: a raw
// protocol-v1 connection (no SDK thread; TLS or plain TCP through
// transport/, as the SDK), Hello, then yaw at yaw_hz and
// frames at rate_hz on the robot's own clock, and a reader that matches every
// Position / NoFix / FRAME_DROPPED with its frame's send time.
//
// Thread safety: all robots run on one thread (the io_context's); the shared
// LoadStats is only touched there.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "tools/loadgen/prepared_scene.h"
#include "transport/tls_context.h"

namespace vlp::loadgen {

struct LoadStats {
  std::uint64_t robots_connected = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t positions_vlp = 0;
  std::uint64_t positions_odom = 0;
  std::uint64_t no_fixes = 0;
  std::uint64_t dropped = 0;
  std::uint64_t unanswered = 0;  // neither answered nor dropped when the robot closed
  std::uint64_t errors = 0;
  std::uint64_t connect_failures = 0;
  double max_position_error_m = 0.0;
  std::vector<std::uint32_t> latencies_us;  // frame sent -> answer received, after warm-up
  // When each of those frames was sent, in ms after `epoch` (same order), so
  // late answers can be placed in time (a freeze of the machine shows up as
  // one burst of them).
  std::vector<std::uint32_t> sent_ms;
  std::chrono::steady_clock::time_point epoch;
  // The server's own part of it (Position.processing_ns: frame read ->
  // answer queued), so a slow figure can be told apart from a slow generator.
  std::vector<std::uint32_t> server_latencies_us;
  bool recording = false;                   // false during warm-up
};

struct RobotSettings {
  boost::asio::ip::tcp::endpoint server;
  // TLS 1.3 verified against this context's CA and server_name, as the
  // SDK does; null: plain TCP.
  std::shared_ptr<transport::TlsContext> tls;
  std::string server_name;
  std::string building;
  std::string credentials;  // a robot credential of the building (Hello.credentials)
  double rate_hz = 30.0;
  double yaw_hz = 100.0;
  // Frames are stamped this long before they are sent: exposure start to
  // the end of readout and on-robot cropping, as on a real camera.
  std::chrono::nanoseconds frame_age{std::chrono::milliseconds(34)};
  // After stop_at, how long a robot waits for the answers to its last frames.
  std::chrono::milliseconds drain{std::chrono::seconds(10)};
  // As the SDK's ClientConfig::sample_hold: yaw samples wait up to this long
  // for the next frame and go out in its write; 0 writes each at once.
  std::chrono::nanoseconds sample_hold{std::chrono::milliseconds(50)};
  std::chrono::steady_clock::time_point stop_at;
  bool idle = false;  // connect, Hello, then only Ping now and then
};

boost::asio::awaitable<void> run_robot(int index, const PreparedScene& scene, const RobotSettings& settings,
                                       LoadStats& stats);

}  // namespace vlp::loadgen
