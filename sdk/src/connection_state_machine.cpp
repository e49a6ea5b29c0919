#include "sdk/src/connection_state_machine.h"

namespace vlp::sdk::internal {

std::optional<ConnectionStatus> ConnectionStateMachine::begin_attempt(const std::string& endpoint) {
  const ConnectionState s = status_.state;
  if (s != ConnectionState::kDisconnected && s != ConnectionState::kBackoff &&
      s != ConnectionState::kConnecting) {
    return std::nullopt;
  }
  status_.state = ConnectionState::kConnecting;
  status_.endpoint = endpoint;
  status_.retry_in_ms = 0;
  status_.session_id.clear();
  return status_;
}

std::optional<ConnectionStatus> ConnectionStateMachine::connected(const std::string& session_id,
                                                                  std::uint64_t map_version) {
  if (status_.state != ConnectionState::kConnecting) return std::nullopt;
  backoff_.reset();
  status_.state = ConnectionState::kConnected;
  status_.attempt = 0;
  status_.session_id = session_id;
  status_.map_version = map_version;
  // The error that preceded this session stays visible until the next one.
  return status_;
}

std::optional<ConnectionStatus> ConnectionStateMachine::attempt_failed(Result error,
                                                                       const std::string& message,
                                                                       bool last_endpoint) {
  if (status_.state != ConnectionState::kConnecting) return std::nullopt;
  status_.last_error = error;
  status_.message = message;
  if (!last_endpoint) return std::nullopt;  // still connecting: the next endpoint follows
  ++status_.attempt;
  return enter_backoff();
}

std::optional<ConnectionStatus> ConnectionStateMachine::session_ended(Result error,
                                                                      const std::string& message) {
  if (status_.state != ConnectionState::kConnected) return std::nullopt;
  if (error == Result::kShuttingDown) backoff_.expect_restart(kRestartBackoffCap, kRestartBackoffWaits);
  status_.state = ConnectionState::kDisconnected;
  status_.last_error = error;
  status_.message = message;
  status_.session_id.clear();
  return status_;
}

std::optional<ConnectionStatus> ConnectionStateMachine::wait() {
  if (status_.state != ConnectionState::kDisconnected) return std::nullopt;
  return enter_backoff();
}

std::optional<ConnectionStatus> ConnectionStateMachine::stop() {
  if (status_.state == ConnectionState::kStopped) return std::nullopt;
  status_.state = ConnectionState::kStopped;
  status_.retry_in_ms = 0;
  status_.session_id.clear();
  return status_;
}

std::optional<ConnectionStatus> ConnectionStateMachine::enter_backoff() {
  status_.state = ConnectionState::kBackoff;
  status_.retry_in_ms = backoff_.next().count();
  return status_;
}

}  // namespace vlp::sdk::internal
