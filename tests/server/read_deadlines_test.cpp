// The session's read deadlines as values (server/read_deadlines.h): one
// deadline per message from its first byte, which reads do not move; a
// handshake deadline from accept until a credential is accepted.
#include "server/read_deadlines.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using namespace std::chrono_literals;
using Clock = ReadDeadlines::Clock;

const ReadDeadlineDurations kDurations{5000ms, 2000ms, 30000ms};

TEST(ReadDeadlines, AMessageHasOneDeadlineFromItsFirstByteWhateverTheReads) {
  const auto t0 = Clock::now();
  ReadDeadlines d(kDurations, t0);
  d.authenticated();
  d.message_started(t0 + 100ms);
  // A byte a second: every read "starts" the message again, which must not
  // move its deadline (the slowloris hole).
  d.message_started(t0 + 1100ms);
  d.message_started(t0 + 2000ms);
  EXPECT_EQ(d.next(), t0 + 2100ms);
  EXPECT_EQ(d.expired(t0 + 2099ms), ReadDeadline::kNone);
  EXPECT_EQ(d.expired(t0 + 2100ms), ReadDeadline::kMessage);
}

TEST(ReadDeadlines, AFinishedMessageStartsTheIdleDeadlineAndTheNextItsOwn) {
  const auto t0 = Clock::now();
  ReadDeadlines d(kDurations, t0);
  d.authenticated();
  d.message_started(t0);
  d.message_finished(t0 + 1s);
  EXPECT_FALSE(d.in_message());
  EXPECT_EQ(d.next(), t0 + 31s);
  EXPECT_EQ(d.expired(t0 + 5s), ReadDeadline::kNone);
  d.message_started(t0 + 20s);
  EXPECT_EQ(d.next(), t0 + 22s);
  EXPECT_EQ(d.expired(t0 + 22s), ReadDeadline::kMessage);
  d.message_finished(t0 + 21s);
  EXPECT_EQ(d.expired(t0 + 50s), ReadDeadline::kNone);
  EXPECT_EQ(d.expired(t0 + 51s), ReadDeadline::kIdle);
}

TEST(ReadDeadlines, TheHandshakeDeadlineHoldsWhateverIsSentUntilAuthenticated) {
  const auto t0 = Clock::now();
  ReadDeadlines d(kDurations, t0);
  // Pings every second keep the connection from being idle, not from the
  // handshake deadline.
  for (int s = 0; s < 5; ++s) {
    d.message_started(t0 + std::chrono::seconds(s));
    d.message_finished(t0 + std::chrono::seconds(s));
  }
  EXPECT_EQ(d.next(), t0 + 5s);
  EXPECT_EQ(d.expired(t0 + 5s), ReadDeadline::kHandshake);
  d.authenticated();
  EXPECT_EQ(d.expired(t0 + 5s), ReadDeadline::kNone);
  EXPECT_EQ(d.next(), t0 + 4s + 30s);
}

TEST(ReadDeadlines, BeingBusyIsNotIdleButDoesNotExtendAMessage) {
  const auto t0 = Clock::now();
  ReadDeadlines d(kDurations, t0);
  d.authenticated();
  d.not_idle(t0 + 29s);
  EXPECT_EQ(d.expired(t0 + 31s), ReadDeadline::kNone);
  d.message_started(t0 + 40s);
  d.not_idle(t0 + 41s);
  EXPECT_EQ(d.expired(t0 + 42s), ReadDeadline::kMessage);
  EXPECT_EQ(d.duration(ReadDeadline::kMessage), 2000ms);
  EXPECT_STREQ(to_string(ReadDeadline::kHandshake), "handshake");
}

}  // namespace
}  // namespace vlp::server
