// A session's phases as values (server/session_state.h), walked message by
// message the way a connection lives: TLS, the handshake, the role's
// messages, a shutdown or a fatal answer, the close; and every event where
// it does not apply, which must change nothing.
#include "server/session_state.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using namespace std::chrono_literals;
using proto::MessageType;
using Clock = SessionState::Clock;

SessionState handshaking() {
  SessionState state;
  EXPECT_TRUE(state.secured());
  return state;
}

SessionState serving(SessionRole role) {
  SessionState state = handshaking();
  if (role != SessionRole::kAdmin) {
    EXPECT_TRUE(state.pipeline_started());
  }
  EXPECT_TRUE(state.authenticated(role));
  return state;
}

TEST(SessionState, StartsSecuringAndReadsNothingBeforeTls) {
  SessionState state;
  EXPECT_EQ(state.phase(), SessionPhase::kSecuring);
  EXPECT_TRUE(state.reading());  // the TLS handshake's bytes, under the handshake deadline
  EXPECT_EQ(state.message_read(MessageType::kHello), MessageAction::kDiscard);
  EXPECT_FALSE(state.authenticated(SessionRole::kPositioning));
  EXPECT_EQ(state.phase(), SessionPhase::kSecuring);
}

TEST(SessionState, BeforeTheCredentialOnlyHelloAndAdminRequestHandshake) {
  SessionState state = handshaking();
  EXPECT_EQ(state.phase(), SessionPhase::kHandshaking);
  EXPECT_FALSE(state.secured());  // once
  EXPECT_EQ(state.message_read(MessageType::kHello), MessageAction::kHello);
  EXPECT_EQ(state.message_read(MessageType::kAdminRequest), MessageAction::kAdminCredential);
  for (MessageType type : {MessageType::kFrame, MessageType::kYaw, MessageType::kOdometry, MessageType::kSlamPose,
                           MessageType::kPing, MessageType::kPong, MessageType::kError}) {
    EXPECT_EQ(state.message_read(type), MessageAction::kBeforeHandshake) << proto::to_string(type);
  }
  EXPECT_EQ(state.role(), SessionRole::kNone);
}

TEST(SessionState, APositioningSessionWalkedMessageByMessage) {
  SessionState state = handshaking();
  EXPECT_EQ(state.message_read(MessageType::kHello), MessageAction::kHello);
  // The pipeline starts while the Hello is checked, the phase after.
  EXPECT_TRUE(state.pipeline_started());
  EXPECT_FALSE(state.pipeline_started());
  EXPECT_EQ(state.pipeline(), PipelineHold::kOwned);
  EXPECT_TRUE(state.authenticated(SessionRole::kPositioning));
  EXPECT_EQ(state.phase(), SessionPhase::kPositioning);
  EXPECT_EQ(state.role(), SessionRole::kPositioning);
  EXPECT_FALSE(state.authenticated(SessionRole::kAdmin));  // no second handshake

  EXPECT_EQ(state.message_read(MessageType::kFrame), MessageAction::kToHandler);
  EXPECT_EQ(state.message_read(MessageType::kYaw), MessageAction::kToHandler);
  EXPECT_EQ(state.message_read(MessageType::kOdometry), MessageAction::kToHandler);
  EXPECT_EQ(state.message_read(MessageType::kSlamPose), MessageAction::kToHandler);  // the handler refuses it
  EXPECT_EQ(state.message_read(MessageType::kPing), MessageAction::kAnswerPing);
  EXPECT_EQ(state.message_read(MessageType::kPong), MessageAction::kIgnore);
  EXPECT_EQ(state.message_read(MessageType::kError), MessageAction::kLogPeerError);
  EXPECT_EQ(state.message_read(MessageType::kHello), MessageAction::kRefuseSecondHello);
  EXPECT_EQ(state.message_read(MessageType::kAdminRequest), MessageAction::kRefuseAdminOnRobot);
  EXPECT_TRUE(state.reading());

  // A fatal answer: queued last, nothing more is read.
  EXPECT_EQ(state.close_after(), SessionState::CloseAfter::kQueueLast);
  EXPECT_EQ(state.phase(), SessionPhase::kClosing);
  EXPECT_FALSE(state.reading());
  EXPECT_TRUE(state.ending());
  EXPECT_EQ(state.message_read(MessageType::kFrame), MessageAction::kDiscard);
  EXPECT_EQ(state.close_after(), SessionState::CloseAfter::kIgnored);  // one last message

  EXPECT_TRUE(state.close());
  EXPECT_TRUE(state.closed());
  EXPECT_FALSE(state.close());
  // What the clean-up needs stays: a robot session, a pipeline to park.
  EXPECT_EQ(state.role(), SessionRole::kPositioning);
  EXPECT_EQ(state.pipeline(), PipelineHold::kOwned);
}

TEST(SessionState, AnAdminSessionRefusesRobotMessages) {
  SessionState state = serving(SessionRole::kAdmin);
  EXPECT_EQ(state.phase(), SessionPhase::kAdmin);
  EXPECT_EQ(state.message_read(MessageType::kAdminRequest), MessageAction::kToHandler);
  EXPECT_EQ(state.message_read(MessageType::kPing), MessageAction::kAnswerPing);
  for (MessageType type :
       {MessageType::kHello, MessageType::kFrame, MessageType::kYaw, MessageType::kOdometry, MessageType::kSlamPose}) {
    EXPECT_EQ(state.message_read(type), MessageAction::kRefuseRobotOnAdmin) << proto::to_string(type);
  }
  EXPECT_FALSE(state.pipeline_started());  // no pipeline on an admin connection
}

TEST(SessionState, ASurveySessionHandsItsDataOn) {
  SessionState state = serving(SessionRole::kSurveying);
  EXPECT_EQ(state.phase(), SessionPhase::kSurveying);
  EXPECT_EQ(state.message_read(MessageType::kSlamPose), MessageAction::kToHandler);
  EXPECT_EQ(state.message_read(MessageType::kFrame), MessageAction::kToHandler);
  EXPECT_EQ(state.message_read(MessageType::kHello), MessageAction::kRefuseSecondHello);
  EXPECT_EQ(state.message_read(MessageType::kAdminRequest), MessageAction::kRefuseAdminOnRobot);
  EXPECT_EQ(state.pipeline(), PipelineHold::kOwned);
  EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kFinishPipeline);
}

TEST(SessionState, NoRoleIsNoAuthentication) {
  SessionState state = handshaking();
  EXPECT_FALSE(state.authenticated(SessionRole::kNone));
  EXPECT_EQ(state.phase(), SessionPhase::kHandshaking);
}

TEST(SessionState, AShutdownFinishesThePipelineThenClosesAfterTheLastMessage) {
  SessionState state = serving(SessionRole::kPositioning);
  EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kFinishPipeline);
  EXPECT_EQ(state.phase(), SessionPhase::kDraining);
  EXPECT_FALSE(state.reading());
  EXPECT_FALSE(state.ending());  // answers still go out
  EXPECT_EQ(state.message_read(MessageType::kFrame), MessageAction::kDiscard);
  EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kIgnored);  // once
  EXPECT_TRUE(state.awaiting_pipeline());
  EXPECT_EQ(state.pipeline(), PipelineHold::kFinishing);

  EXPECT_TRUE(state.pipeline_finished());
  EXPECT_FALSE(state.pipeline_finished());
  EXPECT_FALSE(state.awaiting_pipeline());
  EXPECT_EQ(state.pipeline(), PipelineHold::kFinished);  // not parked at close

  EXPECT_EQ(state.close_after(), SessionState::CloseAfter::kQueueLast);
  EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kIgnored);
  EXPECT_TRUE(state.close());
}

TEST(SessionState, AShutdownOfAnAdminOrHandshakingSessionHasNothingToFinish) {
  SessionState admin = serving(SessionRole::kAdmin);
  EXPECT_EQ(admin.shutdown(), SessionState::Shutdown::kNothingToFinish);
  EXPECT_FALSE(admin.awaiting_pipeline());
  SessionState waiting = handshaking();
  EXPECT_EQ(waiting.shutdown(), SessionState::Shutdown::kNothingToFinish);
  // A Hello checked while the shutdown came no longer makes a session.
  EXPECT_FALSE(waiting.authenticated(SessionRole::kPositioning));
  EXPECT_FALSE(waiting.pipeline_started());
}

TEST(SessionState, BeforeTlsShutdownAndFatalAnswersJustClose) {
  SessionState shut;
  EXPECT_EQ(shut.shutdown(), SessionState::Shutdown::kCloseNow);
  EXPECT_FALSE(shut.reading());
  EXPECT_TRUE(shut.close());
  SessionState refused;
  EXPECT_EQ(refused.close_after(), SessionState::CloseAfter::kCloseNow);
  EXPECT_FALSE(refused.secured());  // a handshake that finishes late changes nothing
  EXPECT_TRUE(refused.close());
}

TEST(SessionState, ATakeoverClosesOnceAndLeavesThePipelineToTheNewConnection) {
  SessionState state = serving(SessionRole::kPositioning);
  EXPECT_TRUE(state.taken_over());
  EXPECT_EQ(state.pipeline(), PipelineHold::kTakenOver);
  EXPECT_FALSE(state.taken_over());
  EXPECT_EQ(state.close_after(), SessionState::CloseAfter::kQueueLast);  // SESSION_REPLACED
  EXPECT_TRUE(state.close());
  EXPECT_EQ(state.pipeline(), PipelineHold::kTakenOver);  // neither parked nor finished here
}

TEST(SessionState, AShutdownAfterATakeoverWaitsForNothing) {
  SessionState state = serving(SessionRole::kPositioning);
  EXPECT_TRUE(state.taken_over());
  EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kNothingToFinish);
}

TEST(SessionState, ATakeoverDuringAShutdownClosesButTheFinishIsStillWaitedFor) {
  SessionState state = serving(SessionRole::kPositioning);
  EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kFinishPipeline);
  EXPECT_TRUE(state.taken_over());
  EXPECT_TRUE(state.awaiting_pipeline());
}

TEST(SessionState, NoTakeoverWithoutAPipelineOrAfterTheClose) {
  SessionState admin = serving(SessionRole::kAdmin);
  EXPECT_FALSE(admin.taken_over());
  SessionState closed = serving(SessionRole::kPositioning);
  EXPECT_TRUE(closed.close());
  EXPECT_FALSE(closed.taken_over());
  EXPECT_EQ(closed.pipeline(), PipelineHold::kOwned);  // parked by the clean-up
}

TEST(SessionState, APeerThatGoesAwayClosesFromAnyPhase) {
  for (SessionRole role : {SessionRole::kAdmin, SessionRole::kPositioning, SessionRole::kSurveying}) {
    SessionState state = serving(role);
    EXPECT_TRUE(state.close());
    EXPECT_EQ(state.phase(), SessionPhase::kClosed);
    EXPECT_EQ(state.close_after(), SessionState::CloseAfter::kIgnored);
    EXPECT_EQ(state.shutdown(), SessionState::Shutdown::kIgnored);
    EXPECT_EQ(state.message_read(MessageType::kPing), MessageAction::kDiscard);
  }
}

TEST(SessionState, AWriteHasADeadlineUntilItIsDone) {
  SessionState state = serving(SessionRole::kPositioning);
  EXPECT_EQ(state.write_deadline(), Clock::time_point::max());
  const Clock::time_point deadline = Clock::now() + 10s;
  EXPECT_TRUE(state.write_started(deadline));
  EXPECT_FALSE(state.write_started(deadline + 1s));  // one write at a time
  EXPECT_EQ(state.write_deadline(), deadline);
  EXPECT_TRUE(state.write_done());
  EXPECT_FALSE(state.write_done());
  EXPECT_EQ(state.write_deadline(), Clock::time_point::max());
}

TEST(SessionState, AClosedSessionHasNoWriteUnderWay) {
  SessionState state = serving(SessionRole::kAdmin);
  EXPECT_TRUE(state.write_started(Clock::now() + 10s));
  EXPECT_TRUE(state.close());
  EXPECT_EQ(state.write_deadline(), Clock::time_point::max());
  EXPECT_FALSE(state.write_done());  // the aborted write's completion
  EXPECT_FALSE(state.write_started(Clock::now() + 10s));
}

TEST(SessionState, NamesForLogs) {
  EXPECT_STREQ(to_string(SessionPhase::kDraining), "draining");
  EXPECT_STREQ(to_string(MessageAction::kRefuseSecondHello), "refuse second hello");
}

}  // namespace
}  // namespace vlp::server
