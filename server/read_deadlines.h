#pragma once
// The deadlines a session's reader is held to, as values, so the rules are
// unit-testable without a socket (tests/server/read_deadlines_test.cpp):
//
//   handshake  from accept until a credential is accepted (a Hello or an
//              AdminRequest with the right token): handshake_timeout_ms.
//   message    from the first byte of a message (its header) until its
//              last (the end of its body): message_timeout_ms. Fixed when
//              the first byte arrives; further reads do not move it.
//   idle       from the end of the last message until the first byte of the
//              next: limits.idle_timeout_ms.
//
// Why one deadline per message, fixed at its first byte: a deadline that
// starts over on every read is held open for ever by a client that sends a
// byte a second (slowloris: 300 such connections trickling a declared
// 120 KB body once held 76 MB). The session's watchdog sleeps until next()
// and, once expired() names a deadline, sends a fatal Error and cancels the
// read (server/session.cpp).
//
// Thread safety: none; one per session, used on its strand.

#include <chrono>

namespace vlp::server {

enum class ReadDeadline { kNone, kHandshake, kMessage, kIdle };
const char* to_string(ReadDeadline deadline);

struct ReadDeadlineDurations {
  std::chrono::milliseconds handshake{5000};
  std::chrono::milliseconds message{10000};
  std::chrono::milliseconds idle{30000};
};

class ReadDeadlines {
 public:
  using Clock = std::chrono::steady_clock;

  ReadDeadlines(ReadDeadlineDurations durations, Clock::time_point connected);

  // Bytes of a message arrived; the first call of a message fixes its deadline.
  void message_started(Clock::time_point now);
  // The message is complete: the idle deadline starts from `now`.
  void message_finished(Clock::time_point now);
  // The session itself holds reading back (a sample backlog, a slow
  // handler): the connection is not idle; the idle deadline starts over.
  void not_idle(Clock::time_point now);
  // A credential was accepted: the handshake deadline no longer applies.
  void authenticated();

  bool in_message() const { return in_message_; }
  bool is_authenticated() const { return authenticated_; }
  // The earliest deadline that applies now.
  Clock::time_point next() const;
  // Which deadline has passed at `now` (the handshake's first), or kNone.
  ReadDeadline expired(Clock::time_point now) const;
  std::chrono::milliseconds duration(ReadDeadline deadline) const;

 private:
  ReadDeadlineDurations durations_;
  Clock::time_point handshake_deadline_;
  Clock::time_point message_deadline_ = Clock::time_point::max();
  Clock::time_point idle_deadline_;
  bool in_message_ = false;
  bool authenticated_ = false;
};

}  // namespace vlp::server
