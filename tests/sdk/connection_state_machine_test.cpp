#include "sdk/src/connection_state_machine.h"

#include <gtest/gtest.h>

namespace vlp::sdk::internal {
namespace {

using std::chrono::milliseconds;

ConnectionStateMachine make_machine() { return ConnectionStateMachine(Backoff(milliseconds(100), milliseconds(800), 5)); }

TEST(ConnectionStateMachine, StartsDisconnected) {
  EXPECT_EQ(make_machine().status().state, ConnectionState::kDisconnected);
}

TEST(ConnectionStateMachine, ConnectsThroughConnecting) {
  auto m = make_machine();
  auto s = m.begin_attempt("a:1");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kConnecting);
  EXPECT_EQ(s->endpoint, "a:1");
  s = m.connected("session-1", 4);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kConnected);
  EXPECT_EQ(s->session_id, "session-1");
  EXPECT_EQ(s->map_version, 4u);
}

// A server that says SHUTTING_DOWN is usually restarting: the robot tries
// again at most kRestartBackoffCap apart, however long it was backing off.
TEST(ConnectionStateMachine, AfterShuttingDownTheWaitsAreShortForARestart) {
  ConnectionStateMachine m(Backoff(milliseconds(200), milliseconds(10'000), 5));
  for (int round = 0; round < 2; ++round) {
    (void)m.begin_attempt("a:1");
    (void)m.connected("s", 1);
    ASSERT_TRUE(m.session_ended(round == 0 ? Result::kConnectionFailed : Result::kShuttingDown, "closed"));
    for (int attempt = 0; attempt < 8; ++attempt) {
      std::optional<ConnectionStatus> s;
      if (attempt == 0) {
        s = m.wait();
      } else {
        (void)m.begin_attempt("a:1");
        s = m.attempt_failed(Result::kConnectionFailed, "refused", true);
      }
      ASSERT_TRUE(s);
      if (round == 1) {
        EXPECT_LE(s->retry_in_ms, kRestartBackoffCap.count()) << "attempt " << attempt;
      } else if (attempt == 7) {
        EXPECT_GT(s->retry_in_ms, 10'000 / 2 - 1) << "an ordinary loss backs off to max";
      }
    }
  }
}

TEST(ConnectionStateMachine, TriesEveryEndpointBeforeBackingOff) {
  auto m = make_machine();
  (void)m.begin_attempt("a:1");
  // The first endpoint failing announces nothing: the second follows.
  EXPECT_FALSE(m.attempt_failed(Result::kConnectionFailed, "refused", false));
  EXPECT_EQ(m.status().state, ConnectionState::kConnecting);
  (void)m.begin_attempt("b:2");
  auto s = m.attempt_failed(Result::kTimeout, "b:2 timed out", true);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kBackoff);
  EXPECT_EQ(s->last_error, Result::kTimeout);
  EXPECT_EQ(s->message, "b:2 timed out");
  EXPECT_EQ(s->attempt, 1u);
  EXPECT_GE(s->retry_in_ms, 50);
  EXPECT_LE(s->retry_in_ms, 100);
}

TEST(ConnectionStateMachine, BackoffGrowsWithFailedRoundsAndResetsOnConnect) {
  auto m = make_machine();
  std::int64_t ceiling_ms = 100;
  for (std::uint32_t round = 1; round <= 5; ++round) {
    (void)m.begin_attempt("a:1");
    auto s = m.attempt_failed(Result::kConnectionFailed, "refused", true);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->attempt, round);
    EXPECT_LE(s->retry_in_ms, ceiling_ms);
    EXPECT_GE(s->retry_in_ms, ceiling_ms / 2);
    ceiling_ms = std::min<std::int64_t>(ceiling_ms * 2, 800);
  }
  (void)m.begin_attempt("a:1");
  auto s = m.connected("s", 1);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->attempt, 0u);
  (void)m.session_ended(Result::kConnectionFailed, "closed");
  s = m.wait();
  ASSERT_TRUE(s);
  EXPECT_LE(s->retry_in_ms, 100) << "a session that ran resets the backoff";
}

TEST(ConnectionStateMachine, SessionEndGoesDisconnectedThenBackoff) {
  auto m = make_machine();
  (void)m.begin_attempt("a:1");
  (void)m.connected("s", 1);
  auto s = m.session_ended(Result::kIdleTimeout, "idle");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kDisconnected);
  EXPECT_EQ(s->last_error, Result::kIdleTimeout);
  EXPECT_TRUE(s->session_id.empty());
  s = m.wait();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kBackoff);
  s = m.begin_attempt("a:1");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kConnecting);
}

TEST(ConnectionStateMachine, IllegalEventsAreIgnored) {
  auto m = make_machine();
  EXPECT_FALSE(m.connected("s", 1));             // not connecting
  EXPECT_FALSE(m.session_ended(Result::kOk, ""));  // no session
  (void)m.begin_attempt("a:1");
  EXPECT_FALSE(m.session_ended(Result::kOk, ""));
  (void)m.connected("s", 1);
  EXPECT_FALSE(m.begin_attempt("a:1"));  // already connected
  EXPECT_EQ(m.status().state, ConnectionState::kConnected);
}

TEST(ConnectionStateMachine, StopIsTerminal) {
  auto m = make_machine();
  (void)m.begin_attempt("a:1");
  (void)m.connected("s", 1);
  auto s = m.stop();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, ConnectionState::kStopped);
  EXPECT_FALSE(m.stop());
  EXPECT_FALSE(m.begin_attempt("a:1"));
  EXPECT_FALSE(m.connected("s", 1));
  EXPECT_FALSE(m.attempt_failed(Result::kTimeout, "", true));
  EXPECT_EQ(m.status().state, ConnectionState::kStopped);
}

}  // namespace
}  // namespace vlp::sdk::internal
