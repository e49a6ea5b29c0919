#include "tools/loadgen/late_answers.h"

#include <gtest/gtest.h>

#include <vector>

namespace vlp::loadgen {
namespace {

TEST(LateAnswers, NoneLateMeansNoBursts) {
  const std::vector<std::uint32_t> latency{100, 200, 20000};  // exactly the threshold is not late
  const std::vector<std::uint32_t> sent{0, 10, 20};
  const LateAnswers late = find_late_answers(latency, sent, 20000);
  EXPECT_EQ(late.late, 0u);
  EXPECT_EQ(late.samples, 3u);
  EXPECT_TRUE(late.bursts.empty());
}

TEST(LateAnswers, ConsecutiveWindowsAreOneBurstAndAGapSplitsThem) {
  // Windows of 100 ms: late answers in windows 5, 6 (one burst), then 9 (another).
  const std::vector<std::uint32_t> sent{510, 550, 520, 640, 700, 950, 120};
  const std::vector<std::uint32_t> latency{30000, 90000, 100, 25000, 100, 21000, 50000};
  const LateAnswers late = find_late_answers(latency, sent, 20000);
  EXPECT_EQ(late.late, 5u);
  ASSERT_EQ(late.bursts.size(), 3u);
  EXPECT_EQ(late.bursts[0].first_window_ms, 100u);
  EXPECT_EQ(late.bursts[0].end_ms, 200u);
  EXPECT_EQ(late.bursts[0].answers, 1u);
  EXPECT_EQ(late.bursts[1].first_window_ms, 500u);
  EXPECT_EQ(late.bursts[1].end_ms, 700u);
  EXPECT_EQ(late.bursts[1].answers, 3u);
  EXPECT_EQ(late.bursts[1].worst_us, 90000u);
  EXPECT_EQ(late.bursts[2].first_window_ms, 900u);
  EXPECT_EQ(late.bursts[2].end_ms, 1000u);
  EXPECT_EQ(late.bursts[2].worst_us, 21000u);
}

TEST(LateAnswers, WindowWidthIsHonouredAndZeroIsOne) {
  const std::vector<std::uint32_t> sent{0, 5, 6};
  const std::vector<std::uint32_t> latency{50, 50, 50};
  EXPECT_EQ(find_late_answers(latency, sent, 10, 2).bursts.size(), 2u);  // windows 0, then 2-3 (window 1 empty)
  EXPECT_EQ(find_late_answers(latency, sent, 10, 0).bursts.size(), 2u);  // 1 ms windows: 0, then 5-6
}

TEST(LateAnswers, UnequalSpansUseTheCommonLength) {
  const std::vector<std::uint32_t> latency{50, 50, 50};
  const std::vector<std::uint32_t> sent{0};
  const LateAnswers late = find_late_answers(latency, sent, 10);
  EXPECT_EQ(late.samples, 1u);
  EXPECT_EQ(late.late, 1u);
}

TEST(LateAnswers, LargestBurstsComeBackInTimeOrder) {
  const std::vector<LateBurst> bursts{{0, 100, 5, 1}, {300, 400, 50, 2}, {600, 700, 1, 3}, {900, 1000, 20, 4}};
  const std::vector<LateBurst> shown = largest_bursts(bursts, 2);
  ASSERT_EQ(shown.size(), 2u);
  EXPECT_EQ(shown[0].first_window_ms, 300u);
  EXPECT_EQ(shown[1].first_window_ms, 900u);
  EXPECT_EQ(largest_bursts(bursts, 10).size(), 4u);
}

}  // namespace
}  // namespace vlp::loadgen
