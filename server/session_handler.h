#pragma once
// What a session does once a credential has made it something: one
// interface, implemented by positioning (positioning_handler.h), survey
// (survey_handler.h) and admin (admin_session_handler.h) sessions, so the
// session (session.h) frames, reads, writes and keeps its phase
// (session_state.h) without knowing which it is.
//
// SessionLink is what a handler may ask of its session; the session
// implements it and outlives its handler.
//
// Thread safety: everything on the session's strand, except describe()
// (any thread, under the session's info mutex) and finish()'s `done`
// (called from the pool).

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <boost/asio/awaitable.hpp>

#include "server/client_message.h"
#include "server/session_state.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

class SessionLink {
 public:
  virtual ~SessionLink() = default;
  // Queues a message for the writer, after any answers handed off before it.
  virtual void enqueue(std::vector<std::uint8_t> encoded) = 0;
  // An Error (counted); a fatal one is the last message.
  virtual void send_refusal(const Refusal& refusal) = 0;
  // Queues a last message, stops reading and closes once it is written.
  virtual void close_after(std::vector<std::uint8_t> last) = 0;
  // A wrong credential: waits the throttle's delay; true if the reply must be fatal.
  virtual boost::asio::awaitable<bool> credential_failed(const char* what) = 0;
  // The handler itself holds reading back (a sample backlog): not idle.
  virtual void not_idle() = 0;
  // A last message is queued or the connection is closed.
  virtual bool ending() const = 0;
  virtual bool closed() const = 0;
  virtual std::string tag() const = 0;  // for logs
};

class SessionHandler {
 public:
  using Clock = std::chrono::steady_clock;

  virtual ~SessionHandler() = default;

  // A message of the session's role (MessageAction::kToHandler), read whole
  // at `received`. The reader waits for it, so a handler may hold reading
  // back (an admin request on the admin pool, a robot's sample backlog).
  virtual boost::asio::awaitable<void> on_message(ClientMessage& message, Clock::time_point received) = 0;
  // The server shuts down: no more input; `done` once what the pipeline
  // holds is answered. False: nothing is waited for.
  virtual bool finish(std::function<void()> done) = 0;
  virtual std::uint64_t unanswered_frames() const = 0;
  // The connection closed; `hold` says whether the pipeline is still this
  // session's (then it may be parked for the robot's reconnect).
  virtual void on_closed(PipelineHold hold) = 0;
  // The admin listing's part that depends on the role; false: not listed
  // (admin connections).
  virtual bool describe(v1::SessionInfo& out) const = 0;
};

}  // namespace vlp::server
