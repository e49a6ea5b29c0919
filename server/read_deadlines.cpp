#include "server/read_deadlines.h"

#include <algorithm>

namespace vlp::server {

const char* to_string(ReadDeadline deadline) {
  switch (deadline) {
    case ReadDeadline::kNone: return "none";
    case ReadDeadline::kHandshake: return "handshake";
    case ReadDeadline::kMessage: return "message";
    case ReadDeadline::kIdle: return "idle";
  }
  return "?";
}

ReadDeadlines::ReadDeadlines(ReadDeadlineDurations durations, Clock::time_point connected)
    : durations_(durations),
      handshake_deadline_(connected + durations.handshake),
      idle_deadline_(connected + durations.idle) {}

void ReadDeadlines::message_started(Clock::time_point now) {
  if (in_message_) return;
  in_message_ = true;
  message_deadline_ = now + durations_.message;
}

void ReadDeadlines::message_finished(Clock::time_point now) {
  in_message_ = false;
  message_deadline_ = Clock::time_point::max();
  idle_deadline_ = now + durations_.idle;
}

void ReadDeadlines::not_idle(Clock::time_point now) {
  if (!in_message_) idle_deadline_ = now + durations_.idle;
}

void ReadDeadlines::authenticated() { authenticated_ = true; }

ReadDeadlines::Clock::time_point ReadDeadlines::next() const {
  Clock::time_point next = in_message_ ? message_deadline_ : idle_deadline_;
  if (!authenticated_) next = std::min(next, handshake_deadline_);
  return next;
}

ReadDeadline ReadDeadlines::expired(Clock::time_point now) const {
  if (!authenticated_ && now >= handshake_deadline_) return ReadDeadline::kHandshake;
  if (in_message_) return now >= message_deadline_ ? ReadDeadline::kMessage : ReadDeadline::kNone;
  return now >= idle_deadline_ ? ReadDeadline::kIdle : ReadDeadline::kNone;
}

std::chrono::milliseconds ReadDeadlines::duration(ReadDeadline deadline) const {
  switch (deadline) {
    case ReadDeadline::kHandshake: return durations_.handshake;
    case ReadDeadline::kMessage: return durations_.message;
    case ReadDeadline::kIdle: return durations_.idle;
    case ReadDeadline::kNone: break;
  }
  return std::chrono::milliseconds{0};
}

}  // namespace vlp::server
