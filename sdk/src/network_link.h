#pragma once
// The network thread: one Boost.Asio io_context running one coroutine that
// connects to the endpoints in order, secures the connection (TLS 1.3
// unless plain TCP was configured: transport/transport.h), handshakes
// (Hello / HelloReply), then
// runs the session as three coroutines racing to the first failure (reader,
// writer, pinger) and, when it ends, backs off and starts over. Only this
// thread touches the socket. Thread-safe: start/stop/wake from any thread.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <vlp/client.h>

#include "sdk/src/clock_offset.h"
#include "sdk/src/frame_pipeline.h"
#include "sdk/src/outbox.h"
#include "transport/tls_context.h"

namespace vlp::sdk::internal {

struct LinkCounters {
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> crops_sent{0};
  std::atomic<std::uint64_t> yaw_sent{0};
  std::atomic<std::uint64_t> odometry_sent{0};
  std::atomic<std::uint64_t> slam_poses_sent{0};
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> bytes_received{0};
  std::atomic<std::uint64_t> frames_dropped_server{0};
  std::atomic<std::uint64_t> errors_received{0};
  std::atomic<std::uint64_t> connects{0};
  std::atomic<std::uint64_t> frames_resent{0};  // written again after a reconnect
};

struct LinkCallbacks {
  std::function<void(const ConnectionStatus&)> on_status;
  std::function<void(const Position&)> on_position;
  std::function<void(const NoFix&)> on_no_fix;
};

// "host:port" or "[v6addr]:port" -> host and port; nullopt if malformed.
struct HostPort {
  std::string host;
  std::string port;
};
std::optional<HostPort> parse_endpoint(const std::string& endpoint);

class NetworkLink {
 public:
  // `tls`: the context connections verify the server with (from
  // config.tls); null for plain TCP (config.tls.plaintext).
  NetworkLink(const ClientConfig& config, std::shared_ptr<transport::TlsContext> tls, Outbox& outbox,
              ServerLimits& limits, LinkCounters& counters, LinkCallbacks callbacks);
  ~NetworkLink();  // stop()

  void start();
  // Closes the connection, announces kStopped and joins the thread.
  void stop();
  // Something was pushed to the outbox.
  void wake_writer();
  std::optional<ClockOffsetSample> clock_offset() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vlp::sdk::internal
