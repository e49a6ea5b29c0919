#include "server/frames_in_flight.h"

#include "server/pipeline_answers.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

QueuedFrame frame(std::uint64_t id) {
  QueuedFrame q;
  q.frame.frame_id = id;
  return q;
}

TEST(FramesInFlight, OneDrainPerBurstAndTheOldestMakesRoom) {
  FramesInFlight frames(2);
  EXPECT_TRUE(frames.push(frame(1)).schedule_drain);
  EXPECT_FALSE(frames.push(frame(2)).schedule_drain) << "a drain is already scheduled";
  FramesInFlight::Pushed third = frames.push(frame(3));
  ASSERT_TRUE(third.evicted.has_value());
  EXPECT_EQ(third.evicted->frame.frame_id, 1u);
  EXPECT_EQ(frames.next_for_drain()->frame.frame_id, 2u);
  EXPECT_EQ(frames.next_for_drain()->frame.frame_id, 3u);
  EXPECT_FALSE(frames.next_for_drain().has_value());
  EXPECT_TRUE(frames.push(frame(4)).schedule_drain) << "the empty queue ended the drain";
}

TEST(FramesInFlight, StopTakesNoMoreButKeepsWhatWaits) {
  FramesInFlight frames(4);
  ASSERT_TRUE(frames.push(frame(1)).accepted);
  frames.stop();
  EXPECT_FALSE(frames.push(frame(2)).accepted);
  EXPECT_EQ(frames.pop()->frame.frame_id, 1u);
  EXPECT_FALSE(frames.pop().has_value());
}

TEST(FramesInFlight, DroppedFrameNamesItsIdAndTheLimit) {
  const InputRefusal r = frame_dropped(17, 8, "pace frames by their answers");
  EXPECT_EQ(r.kind, InputRefusal::Kind::kFrameDropped);
  EXPECT_EQ(r.frame_id, 17u);
  EXPECT_EQ(r.error.message, "frame 17 dropped: more than 8 frames were waiting; pace frames by their answers");
}

}  // namespace
}  // namespace vlp::server
