// The outbox between positioning and the MQTT publisher, on an injected
// clock: the feed's per-robot rate limit, the newest pending position sent
// when its slot begins, the bounded queue's drop-oldest, counted, and a
// session's leave sending where it stopped.
#include "server/mqtt_outbox.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using namespace std::chrono_literals;

LatestPosition at(double x_m) {
  LatestPosition p;
  p.fix.pose.x_m = x_m;
  return p;
}

std::uint64_t dropped(const MqttCounters& c, MqttDropReason reason) {
  return c.dropped_by_reason[static_cast<std::size_t>(reason)].load();
}

TEST(MqttOutboxTest, ThirtyHertzGoesOutAtTheRateWithTheNewestAtEachSlot) {
  auto counters = std::make_shared<MqttCounters>();
  MqttOutbox outbox(10.0, kMaxMqttQueuedPositions, counters);
  const FeedRobot robot{"lab", "r1", 7};
  const std::chrono::nanoseconds frame = std::chrono::nanoseconds(1s) / 30;
  std::vector<double> sent_x;
  for (int i = 0; i < 90; ++i) {
    const auto now = i * frame;
    outbox.position(robot, at(i), now);
    for (const MqttPosition& p : outbox.take(now + 5ms, 100)) sent_x.push_back(p.position.fix.pose.x_m);
  }
  // 3 s at 10 Hz.
  EXPECT_GE(sent_x.size(), 29u);
  EXPECT_LE(sent_x.size(), 31u);
  EXPECT_EQ(sent_x.front(), 0.0);
  // Each one sent is the newest there was when its slot began: ~3 frames apart.
  for (std::size_t i = 1; i < sent_x.size(); ++i) EXPECT_NEAR(sent_x[i] - sent_x[i - 1], 3.0, 1.0) << i;
  EXPECT_EQ(dropped(*counters, MqttDropReason::kQueueFull), 0u);
}

TEST(MqttOutboxTest, RobotsAreLimitedEachOnTheirOwn) {
  auto counters = std::make_shared<MqttCounters>();
  MqttOutbox outbox(10.0, kMaxMqttQueuedPositions, counters);
  outbox.position(FeedRobot{"lab", "r1", 1}, at(1), 0ms);
  outbox.position(FeedRobot{"lab", "r2", 2}, at(2), 1ms);
  outbox.position(FeedRobot{"lab", "r1", 1}, at(3), 2ms);  // r1's slot is used: pending
  const std::vector<MqttPosition> now = outbox.take(3ms, 100);
  ASSERT_EQ(now.size(), 2u);
  EXPECT_EQ(now[0].robot.robot_id, "r1");
  EXPECT_EQ(now[1].robot.robot_id, "r2");
  EXPECT_TRUE(outbox.take(50ms, 100).empty());
  const std::vector<MqttPosition> later = outbox.take(100ms, 100);
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(later[0].position.fix.pose.x_m, 3.0);
}

TEST(MqttOutboxTest, AFullQueueDropsTheOldestAndCountsIt) {
  auto counters = std::make_shared<MqttCounters>();
  MqttOutbox outbox(10.0, 3, counters);
  for (std::uint64_t session = 1; session <= 5; ++session) {
    outbox.position(FeedRobot{"lab", "r" + std::to_string(session), session}, at(static_cast<double>(session)), 0ms);
  }
  EXPECT_EQ(outbox.queued(), 3u);
  EXPECT_EQ(dropped(*counters, MqttDropReason::kQueueFull), 2u);
  const std::vector<MqttPosition> kept = outbox.take(0ms, 2);
  ASSERT_EQ(kept.size(), 2u);  // at most `max`, oldest first
  EXPECT_EQ(kept[0].robot.robot_id, "r3");
  EXPECT_EQ(kept[1].robot.robot_id, "r4");
  EXPECT_EQ(outbox.queued(), 1u);
}

TEST(MqttOutboxTest, ALeavingSessionSendsWhereItStoppedAndForgetsItsRate) {
  auto counters = std::make_shared<MqttCounters>();
  MqttOutbox outbox(1.0, kMaxMqttQueuedPositions, counters);
  const FeedRobot robot{"lab", "r1", 9};
  outbox.position(robot, at(1), 0ms);
  outbox.position(robot, at(2), 10ms);
  ASSERT_EQ(outbox.take(20ms, 100).size(), 1u);
  outbox.session_left(9);
  const std::vector<MqttPosition> last = outbox.take(30ms, 100);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].position.fix.pose.x_m, 2.0);
  // A new session of the robot starts a new grid: its first goes out at once.
  outbox.position(FeedRobot{"lab", "r1", 10}, at(3), 40ms);
  EXPECT_EQ(outbox.take(41ms, 100).size(), 1u);
  outbox.session_left(12345);  // unknown: nothing happens
}

}  // namespace
}  // namespace vlp::server
