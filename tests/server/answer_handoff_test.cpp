// Answers from the worker pool to a session's writer (server/answer_handoff.h):
// sent directly only while the writer is idle, otherwise handed off whole
// and in order; nothing after the close.
#include "server/answer_handoff.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using Bytes = AnswerHandoff::Bytes;

// A socket that takes up to `room` bytes.
struct FakeSocket {
  std::size_t room = 1 << 20;
  Bytes written;
  std::optional<std::size_t> operator()(std::span<const std::uint8_t> bytes) {
    const std::size_t n = std::min(room, bytes.size());
    written.insert(written.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    room -= n;
    return n;
  }
};

TEST(AnswerHandoff, UntilTheWriterIsIdleAnswersAreHandedOffInOrder) {
  AnswerHandoff handoff;
  FakeSocket socket;
  EXPECT_EQ(handoff.offer(Bytes{1}, socket), AnswerHandoff::Offered::kFirstHandedOff);
  EXPECT_EQ(handoff.offer(Bytes{2}, socket), AnswerHandoff::Offered::kHandedOff);
  EXPECT_TRUE(socket.written.empty());
  EXPECT_FALSE(handoff.open_direct());  // they go first
  EXPECT_EQ(handoff.take(), (std::vector<Bytes>{{1}, {2}}));
  EXPECT_TRUE(handoff.take().empty());
}

TEST(AnswerHandoff, AnIdleWriterLetsAnswersGoStraightToTheSocket) {
  AnswerHandoff handoff;
  FakeSocket socket;
  EXPECT_TRUE(handoff.open_direct());
  EXPECT_EQ(handoff.offer(Bytes{1, 2}, socket), AnswerHandoff::Offered::kSent);
  EXPECT_EQ(socket.written, (Bytes{1, 2}));
  // The writer takes over (a message queued on the strand): no more direct sends.
  EXPECT_TRUE(handoff.take().empty());
  EXPECT_EQ(handoff.offer(Bytes{3}, socket), AnswerHandoff::Offered::kFirstHandedOff);
  EXPECT_EQ(socket.written, (Bytes{1, 2}));
}

TEST(AnswerHandoff, APartlySentAnswersRestGoesThroughTheWriterFirst) {
  AnswerHandoff handoff;
  FakeSocket socket;
  socket.room = 2;
  EXPECT_TRUE(handoff.open_direct());
  EXPECT_EQ(handoff.offer(Bytes{1, 2, 3}, socket), AnswerHandoff::Offered::kFirstHandedOff);
  EXPECT_EQ(handoff.offer(Bytes{4}, socket), AnswerHandoff::Offered::kHandedOff);
  EXPECT_EQ(socket.written, (Bytes{1, 2}));
  EXPECT_EQ(handoff.take(), (std::vector<Bytes>{{3}, {4}}));
}

TEST(AnswerHandoff, ATransportThatWritesOnlyOnItsStrandHandsEverythingOff) {
  AnswerHandoff handoff;
  EXPECT_TRUE(handoff.open_direct());
  const auto tls = [](std::span<const std::uint8_t>) -> std::optional<std::size_t> { return std::nullopt; };
  EXPECT_EQ(handoff.offer(Bytes{1}, tls), AnswerHandoff::Offered::kFirstHandedOff);
  EXPECT_EQ(handoff.take(), (std::vector<Bytes>{{1}}));
}

TEST(AnswerHandoff, NothingIsSentOrKeptAfterTheClose) {
  AnswerHandoff handoff;
  FakeSocket socket;
  EXPECT_EQ(handoff.offer(Bytes{1}, socket), AnswerHandoff::Offered::kFirstHandedOff);
  handoff.close();
  EXPECT_TRUE(handoff.take().empty());
  EXPECT_FALSE(handoff.open_direct());
  EXPECT_EQ(handoff.offer(Bytes{2}, socket), AnswerHandoff::Offered::kDropped);
  EXPECT_TRUE(socket.written.empty());
}

}  // namespace
}  // namespace vlp::server
