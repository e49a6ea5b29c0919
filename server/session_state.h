#pragma once
// What a session (server/session.h) is doing, as values: its phase, what it
// was authenticated as, where its pipeline is, whether a write
// is under way, and what each message read means in the phase it arrives
// in. Events come in, decisions go out; nothing here touches a socket, a
// timer or a pipeline, so every transition, legal or not, is unit-tested
// (tests/server/session_state_test.cpp) and the session's coroutines only
// carry the decisions out.
//
//   kSecuring ──secured──> kHandshaking ──authenticated──> kAdmin
//       │                       │                          kPositioning
//       │                       │                          kSurveying
//       │                       └──────────┬────────────────────┘
//       │                          shutdown│ (reading stops; the
//       │                                  v  pipeline answers its frames)
//       │                              kDraining
//       │                                  │ close_after (a last message)
//       │       any phase but kSecuring ───┴──> kClosing ──close──> kClosed
//       └──────────── close (nothing can be said before TLS) ──────────^
//
// An event that does not apply in the current phase changes nothing and
// says so (false, or kIgnored): a late callback (a pipeline's takeover, a
// shutdown, a finished write) meets a session that has moved on.
//
// Thread safety: none; one per session, used on its strand.

#include <chrono>
#include <cstdint>

#include "proto/framing.h"

namespace vlp::server {

enum class SessionPhase : std::uint8_t {
  kSecuring,     // the transport's handshake (TLS); nothing can be said to the client yet
  kHandshaking,  // until a Hello or an AdminRequest with an accepted credential
  kAdmin,
  kPositioning,
  kSurveying,
  kDraining,  // shutting down: no more input, the pipeline answers what it holds
  kClosing,   // a last message is queued: closed once it is written
  kClosed,
};
const char* to_string(SessionPhase phase);

// What the credential made the session; kept through kDraining..kClosed,
// where the phase no longer says it.
enum class SessionRole : std::uint8_t { kNone, kAdmin, kPositioning, kSurveying };

// A robot session's pipeline (positioning or survey). A positioning one may
// outlive the session (server/robot_continuity.h).
enum class PipelineHold : std::uint8_t {
  kNone,       // no pipeline (yet, or an admin session)
  kOwned,      // answers this session; at close a positioning one is parked or finished
  kTakenOver,  // the robot's new connection answers from it now
  kFinishing,  // shutdown: finishing its frames, waited for
  kFinished,
};

// What to do with a message read whole.
enum class MessageAction : std::uint8_t {
  kDiscard,                // the session stopped reading before it came
  kHello,                  // a robot's handshake
  kAdminCredential,        // an admin tool's handshake (its first request)
  kBeforeHandshake,        // anything else before a credential: counted and refused
  kAnswerPing,
  kIgnore,                 // a Pong
  kLogPeerError,           // an Error the peer reports
  kToHandler,              // the role's business: an admin request, a robot's data
  kRefuseSecondHello,      // ALREADY_HANDSHAKEN
  kRefuseAdminOnRobot,     // PERMISSION_DENIED: admin requests need their own connection
  kRefuseRobotOnAdmin,     // HANDSHAKE_REQUIRED: robot messages need a Hello
};
const char* to_string(MessageAction action);

class SessionState {
 public:
  using Clock = std::chrono::steady_clock;

  SessionPhase phase() const { return phase_; }
  SessionRole role() const { return role_; }
  PipelineHold pipeline() const { return pipeline_; }
  // Input is read and held to its deadlines (server/read_deadlines.h).
  bool reading() const { return phase_ <= SessionPhase::kSurveying; }
  // A last message is queued or the session is closed: nothing more is read or started.
  bool ending() const { return phase_ >= SessionPhase::kClosing; }
  bool closed() const { return phase_ == SessionPhase::kClosed; }
  // When the write under way counts as stalled; max() with none under way.
  Clock::time_point write_deadline() const { return write_deadline_; }

  // The transport's handshake finished: kSecuring -> kHandshaking.
  bool secured();
  // A credential was accepted as `role` (not kNone): kHandshaking -> its phase.
  bool authenticated(SessionRole role);
  // A pipeline now answers this session: kNone -> kOwned.
  bool pipeline_started();

  // What a message of `type`, read whole, means now.
  MessageAction message_read(proto::MessageType type) const;

  enum class Shutdown : std::uint8_t {
    kIgnored,          // already draining, closing or closed
    kCloseNow,         // nothing said yet (TLS unfinished): just close
    kFinishPipeline,   // finish the pipeline, wait (pipeline_finished), then close_after
    kNothingToFinish,  // close_after at once
  };
  // The server shuts down: reading stops (kDraining).
  Shutdown shutdown();
  // The finishing pipeline answered its last frame.
  bool pipeline_finished();
  // A shutdown finishes the pipeline and has not heard back yet.
  bool awaiting_pipeline() const { return pipeline_ == PipelineHold::kFinishing; }
  // The robot's new connection took the pipeline over; true: close this
  // session with SESSION_REPLACED.
  bool taken_over();

  enum class CloseAfter : std::uint8_t {
    kIgnored,    // already closing or closed
    kCloseNow,   // nothing can be said before TLS: just close
    kQueueLast,  // queue the last message; reading stops, kClosing
  };
  // A fatal answer is to be the last message.
  CloseAfter close_after();
  // The connection is closed; false if it already was. role() and
  // pipeline() stay as they were, for the clean-up.
  bool close();

  // The writer handed a batch to the transport; it must finish by `deadline`.
  bool write_started(Clock::time_point deadline);
  bool write_done();

 private:
  SessionPhase phase_ = SessionPhase::kSecuring;
  SessionRole role_ = SessionRole::kNone;
  PipelineHold pipeline_ = PipelineHold::kNone;
  Clock::time_point write_deadline_ = Clock::time_point::max();
};

}  // namespace vlp::server
