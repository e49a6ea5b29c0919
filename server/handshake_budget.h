#pragma once
// What a connection may spend before it has presented an accepted
// credential (in a Hello or an AdminRequest), as values, so the rules are
// unit-testable (tests/server/handshake_budget_test.cpp):
//
//   - at most kMaxMessagesBeforeHandshake messages of any kind (Ping, Pong,
//     Error, unparseable bodies and failed credentials count too); the
//     reply to the last one that does not authenticate is fatal;
//   - at most kMaxBodyBytesBeforeHandshake per body, refused from the header
//     (MESSAGE_TOO_LARGE, fatal) before the body is read or parsed;
//   - at most kMaxCredentialFailuresPerConnection wrong credentials; the
//     reply to the last is fatal.
//
// Why: before authentication a peer is anyone on the building's network.
// Bodies were parsed on the I/O thread before any credential check (four
// 4 MB AdminRequests with a wrong token cost 147 MB and stalled a robot's
// Ping to 759 ms), Pings kept a connection open without a Hello, and one
// connection tried 2,000 admin tokens in 1.1 s. With these limits an
// unauthenticated client costs at most 64 KiB of parsing per message and
// holds its connection at most the handshake deadline (read_deadlines.h).
// The delays between failures and the per-address limits are the
// CredentialThrottle's (credential_throttle.h).
//
// Thread safety: none; one per session, used on its strand.

#include <cstddef>
#include <optional>

#include "proto/framing.h"
#include "server/client_message.h"

namespace vlp::server {

inline constexpr int kMaxMessagesBeforeHandshake = 8;
// A Hello is a few hundred bytes and an AdminRequest without a map fewer;
// larger requests (map uploads) follow a first, small one that carries the
// token (vlp-admin does so: admin/admin_client.cpp).
inline constexpr std::size_t kMaxBodyBytesBeforeHandshake = proto::kMaxBodyBytesBeforeHandshake;
inline constexpr int kMaxCredentialFailuresPerConnection = 3;

class HandshakeBudget {
 public:
  // A header arrived, announcing `body_bytes`: the message counts.
  // nullopt: read its body; else the fatal refusal to send instead.
  std::optional<Refusal> admit(std::size_t body_bytes);
  // A credential was wrong. True: that was the last one this connection
  // may try (the reply is fatal).
  bool credential_failed();
  void authenticated() { authenticated_ = true; }

  bool is_authenticated() const { return authenticated_; }
  // No more messages may come before a credential is accepted: the reply
  // to the current one, if it did not authenticate, is fatal.
  bool exhausted() const { return !authenticated_ && messages_ >= kMaxMessagesBeforeHandshake; }
  int messages() const { return messages_; }
  int credential_failures() const { return credential_failures_; }

 private:
  int messages_ = 0;
  int credential_failures_ = 0;
  bool authenticated_ = false;
};

}  // namespace vlp::server
