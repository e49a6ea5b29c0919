#include "server/session_state.h"

namespace vlp::server {

const char* to_string(SessionPhase phase) {
  switch (phase) {
    case SessionPhase::kSecuring: return "securing";
    case SessionPhase::kHandshaking: return "handshaking";
    case SessionPhase::kAdmin: return "admin";
    case SessionPhase::kPositioning: return "positioning";
    case SessionPhase::kSurveying: return "surveying";
    case SessionPhase::kDraining: return "draining";
    case SessionPhase::kClosing: return "closing";
    case SessionPhase::kClosed: return "closed";
  }
  return "?";
}

const char* to_string(MessageAction action) {
  switch (action) {
    case MessageAction::kDiscard: return "discard";
    case MessageAction::kHello: return "hello";
    case MessageAction::kAdminCredential: return "admin credential";
    case MessageAction::kBeforeHandshake: return "before handshake";
    case MessageAction::kAnswerPing: return "answer ping";
    case MessageAction::kIgnore: return "ignore";
    case MessageAction::kLogPeerError: return "log peer error";
    case MessageAction::kToHandler: return "to handler";
    case MessageAction::kRefuseSecondHello: return "refuse second hello";
    case MessageAction::kRefuseAdminOnRobot: return "refuse admin on robot";
    case MessageAction::kRefuseRobotOnAdmin: return "refuse robot on admin";
  }
  return "?";
}

bool SessionState::secured() {
  if (phase_ != SessionPhase::kSecuring) return false;
  phase_ = SessionPhase::kHandshaking;
  return true;
}

bool SessionState::authenticated(SessionRole role) {
  if (phase_ != SessionPhase::kHandshaking) return false;
  switch (role) {
    case SessionRole::kNone: return false;
    case SessionRole::kAdmin: phase_ = SessionPhase::kAdmin; break;
    case SessionRole::kPositioning: phase_ = SessionPhase::kPositioning; break;
    case SessionRole::kSurveying: phase_ = SessionPhase::kSurveying; break;
  }
  role_ = role;
  return true;
}

bool SessionState::pipeline_started() {
  // Started while the Hello is checked, before the phase says positioning.
  if (phase_ != SessionPhase::kHandshaking || pipeline_ != PipelineHold::kNone) return false;
  pipeline_ = PipelineHold::kOwned;
  return true;
}

MessageAction SessionState::message_read(proto::MessageType type) const {
  using proto::MessageType;
  if (!reading() || phase_ == SessionPhase::kSecuring) return MessageAction::kDiscard;
  if (phase_ == SessionPhase::kHandshaking) {
    if (type == MessageType::kHello) return MessageAction::kHello;
    if (type == MessageType::kAdminRequest) return MessageAction::kAdminCredential;
    return MessageAction::kBeforeHandshake;
  }
  switch (type) {
    case MessageType::kPing: return MessageAction::kAnswerPing;
    case MessageType::kPong: return MessageAction::kIgnore;
    case MessageType::kError: return MessageAction::kLogPeerError;
    default: break;
  }
  if (phase_ == SessionPhase::kAdmin) {
    return type == MessageType::kAdminRequest ? MessageAction::kToHandler : MessageAction::kRefuseRobotOnAdmin;
  }
  if (type == MessageType::kHello) return MessageAction::kRefuseSecondHello;
  if (type == MessageType::kAdminRequest) return MessageAction::kRefuseAdminOnRobot;
  return MessageAction::kToHandler;
}

SessionState::Shutdown SessionState::shutdown() {
  if (!reading()) return Shutdown::kIgnored;
  if (phase_ == SessionPhase::kSecuring) {
    phase_ = SessionPhase::kClosing;  // close() follows at once
    return Shutdown::kCloseNow;
  }
  phase_ = SessionPhase::kDraining;
  if (pipeline_ != PipelineHold::kOwned) return Shutdown::kNothingToFinish;
  pipeline_ = PipelineHold::kFinishing;
  return Shutdown::kFinishPipeline;
}

bool SessionState::pipeline_finished() {
  if (pipeline_ != PipelineHold::kFinishing) return false;
  pipeline_ = PipelineHold::kFinished;
  return true;
}

bool SessionState::taken_over() {
  if (closed() || pipeline_ == PipelineHold::kNone || pipeline_ == PipelineHold::kTakenOver) return false;
  // A pipeline already finishing for a shutdown goes on finishing (and is
  // waited for); only one still owned is the new connection's now.
  if (pipeline_ == PipelineHold::kOwned) pipeline_ = PipelineHold::kTakenOver;
  return true;
}

SessionState::CloseAfter SessionState::close_after() {
  if (ending()) return CloseAfter::kIgnored;
  if (phase_ == SessionPhase::kSecuring) {
    phase_ = SessionPhase::kClosing;  // close() follows at once
    return CloseAfter::kCloseNow;
  }
  phase_ = SessionPhase::kClosing;
  return CloseAfter::kQueueLast;
}

bool SessionState::close() {
  if (closed()) return false;
  phase_ = SessionPhase::kClosed;
  write_deadline_ = Clock::time_point::max();
  return true;
}

bool SessionState::write_started(Clock::time_point deadline) {
  if (closed() || write_deadline_ != Clock::time_point::max()) return false;
  write_deadline_ = deadline;
  return true;
}

bool SessionState::write_done() {
  if (write_deadline_ == Clock::time_point::max()) return false;
  write_deadline_ = Clock::time_point::max();
  return true;
}

}  // namespace vlp::server
