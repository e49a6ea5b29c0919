// The robot board: latest positions and counts per session, kept after it ends.
#include "server/robot_board.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

Fix fix_at(double x_m, FixSource source) {
  Fix f;
  f.pose.x_m = x_m;
  f.source = source;
  if (source == FixSource::kVlp) f.led_ids = {3, 7};
  return f;
}

TEST(RobotBoard, ATrackKeepsTheLatestPositionAndCounts) {
  RobotBoard board;
  auto track = board.open("lab", "r1", 5, 1000);
  track->position(10, fix_at(1.0, FixSource::kVlp), 2, 2000);
  track->position(20, fix_at(1.5, FixSource::kOdom), 2, 3000);
  track->no_fix();
  const std::vector<RobotSnapshot> robots = board.building("lab");
  ASSERT_EQ(robots.size(), 1u);
  const RobotSnapshot& r = robots[0];
  EXPECT_EQ(r.robot_id, "r1");
  EXPECT_EQ(r.session_id, 5u);
  EXPECT_TRUE(r.session_open);
  EXPECT_EQ(r.counts.vlp_fixes, 1u);
  EXPECT_EQ(r.counts.odometry_fixes, 1u);
  EXPECT_EQ(r.counts.no_fixes, 1u);
  ASSERT_TRUE(r.latest);
  EXPECT_EQ(r.latest->t_ns, 20);
  EXPECT_DOUBLE_EQ(r.latest->fix.pose.x_m, 1.5);
  EXPECT_EQ(r.latest->fix.source, FixSource::kOdom);
  EXPECT_TRUE(r.latest->fix.led_ids.empty());
  EXPECT_EQ(r.latest->answered_unix_ns, 3000);
}

TEST(RobotBoard, BuildingsAreApartAndSortedByRobot) {
  RobotBoard board;
  board.open("b", "z", 1, 0);
  board.open("a", "y", 2, 0);
  board.open("b", "c", 3, 0);
  board.open("bb", "x", 4, 0);
  const std::vector<RobotSnapshot> b = board.building("b");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].robot_id, "c");
  EXPECT_EQ(b[1].robot_id, "z");
  EXPECT_TRUE(board.building("nowhere").empty());
  EXPECT_EQ(board.all().size(), 4u);
}

TEST(RobotBoard, AnEndedSessionStaysReadableAndTheNextStartsFromItsPosition) {
  RobotBoard board;
  auto first = board.open("lab", "r1", 1, 0);
  first->position(10, fix_at(2.0, FixSource::kVlp), 1, 100);
  board.close(first);
  ASSERT_EQ(board.building("lab").size(), 1u);
  EXPECT_FALSE(board.building("lab")[0].session_open);
  auto second = board.open("lab", "r1", 2, 200);
  const RobotSnapshot s = board.building("lab")[0];
  EXPECT_EQ(s.session_id, 2u);
  EXPECT_TRUE(s.session_open);
  EXPECT_EQ(s.counts.answered(), 0u);
  ASSERT_TRUE(s.latest) << "the last known position until a new one";
  EXPECT_DOUBLE_EQ(s.latest->fix.pose.x_m, 2.0);
  // The replaced track's late close does not close the new session.
  board.close(first);
  EXPECT_TRUE(board.building("lab")[0].session_open);
}

TEST(RobotBoard, ForgetsTheLongestSilentEndedRobotsBeyondItsCap) {
  RobotBoard board;
  auto live = board.open("lab", "live", 1, 0);
  for (std::size_t i = 0; i < kMaxRememberedRobots + 5; ++i) {
    auto t = board.open("lab", "r" + std::to_string(i), 10 + i, static_cast<std::int64_t>(i));
    board.close(t);
  }
  EXPECT_EQ(board.size(), kMaxRememberedRobots + 1);
  const std::vector<RobotSnapshot> robots = board.building("lab");
  bool oldest_kept = false;
  bool live_kept = false;
  for (const RobotSnapshot& r : robots) {
    oldest_kept = oldest_kept || r.robot_id == "r0";
    live_kept = live_kept || r.robot_id == "live";
  }
  EXPECT_FALSE(oldest_kept);
  EXPECT_TRUE(live_kept) << "a live session is never forgotten";
}

}  // namespace
}  // namespace vlp::server
