#pragma once
// The client's connection states and the legal moves between them, kept
// apart from the sockets so the rules are unit-testable:
//
//   kDisconnected --begin_attempt--> kConnecting --connected--> kConnected
//   kConnecting --attempt_failed--> kConnecting (next endpoint) | kBackoff (all tried)
//   kConnected --session_ended--> kDisconnected --wait--> kBackoff
//   kBackoff --begin_attempt--> kConnecting
//   any --stop--> kStopped (terminal)
//
// Every method returns the status to announce, or nullopt when there is
// nothing to announce: the event is not legal in the current state (it is
// ignored), or a failed endpoint is followed by the next one. Not
// thread-safe: the network thread owns it.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include <vlp/types.h>

#include "sdk/src/backoff.h"

namespace vlp::sdk::internal {

// After the server's SHUTTING_DOWN (a restart, usually) the reconnect waits
// are at most this, for this many waits (~45 s of a restart at their mean
// of ~0.4 s), so robots are back within about half a second of the
// restarted server listening (Backoff::expect_restart).
inline constexpr std::chrono::milliseconds kRestartBackoffCap{500};
inline constexpr std::uint32_t kRestartBackoffWaits = 120;

class ConnectionStateMachine {
 public:
  explicit ConnectionStateMachine(Backoff backoff) : backoff_(std::move(backoff)) {}

  std::optional<ConnectionStatus> begin_attempt(const std::string& endpoint);
  std::optional<ConnectionStatus> connected(const std::string& session_id, std::uint64_t map_version);
  // One endpoint failed. last_endpoint: it was the last of the list, so the
  // round is over and the machine backs off (retry_in_ms says how long).
  std::optional<ConnectionStatus> attempt_failed(Result error, const std::string& message,
                                                 bool last_endpoint);
  // An established session ended (server closed, timeout, fatal error).
  std::optional<ConnectionStatus> session_ended(Result error, const std::string& message);
  // After session_ended: wait before reconnecting, so a server that accepts
  // and drops at once is not hammered.
  std::optional<ConnectionStatus> wait();
  std::optional<ConnectionStatus> stop();

  const ConnectionStatus& status() const { return status_; }
  // kBackoff: how long to wait.
  std::chrono::milliseconds retry_in() const { return std::chrono::milliseconds(status_.retry_in_ms); }

 private:
  std::optional<ConnectionStatus> enter_backoff();

  Backoff backoff_;
  ConnectionStatus status_;
};

}  // namespace vlp::sdk::internal
