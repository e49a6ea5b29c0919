#include "sdk/src/clock_offset.h"

#include <gtest/gtest.h>

namespace vlp::sdk::internal {
namespace {

TEST(ClockOffset, SymmetricLegsGiveTheExactOffset) {
  ClockOffsetEstimator estimator;
  // Robot sends at 1000; 10 ns each way; server 5000 ahead, holds 4 ns.
  ASSERT_TRUE(estimator.add(1000, 6010, 6014, 1024));
  const auto sample = estimator.estimate();
  ASSERT_TRUE(sample);
  EXPECT_EQ(sample->offset_ns, 5000);
  EXPECT_EQ(sample->round_trip_ns, 20);
}

TEST(ClockOffset, ShortestRoundTripWins) {
  ClockOffsetEstimator estimator;
  ASSERT_TRUE(estimator.add(0, 5100, 5100, 300));  // slow: 300 ns round trip
  ASSERT_TRUE(estimator.add(1000, 6010, 6010, 1020));
  ASSERT_TRUE(estimator.add(2000, 7200, 7200, 2250));
  EXPECT_EQ(estimator.estimate()->round_trip_ns, 20);
  EXPECT_EQ(estimator.estimate()->offset_ns, 5000);
}

TEST(ClockOffset, OldSamplesAgeOut) {
  ClockOffsetEstimator estimator;
  ASSERT_TRUE(estimator.add(0, 100, 100, 2));  // the best, then pushed out
  for (std::size_t i = 0; i < kClockOffsetSamples; ++i) {
    const std::int64_t t0 = 1000 * static_cast<std::int64_t>(i + 1);
    ASSERT_TRUE(estimator.add(t0, t0 + 205, t0 + 205, t0 + 10));
  }
  EXPECT_EQ(estimator.estimate()->round_trip_ns, 10);
  EXPECT_EQ(estimator.estimate()->offset_ns, 200);
}

TEST(ClockOffset, ImpossibleStampsAreRefused) {
  ClockOffsetEstimator estimator;
  EXPECT_FALSE(estimator.add(100, 0, 0, 50));      // received before sent
  EXPECT_FALSE(estimator.add(0, 100, 50, 200));    // server sent before it received
  EXPECT_FALSE(estimator.add(0, 100, 300, 100));   // held longer than the round trip
  EXPECT_FALSE(estimator.estimate());
}

TEST(ClockOffset, LargeClockValuesDoNotOverflow) {
  ClockOffsetEstimator estimator;
  const std::int64_t big = 4'000'000'000'000'000'000;  // ~127 years in ns
  ASSERT_TRUE(estimator.add(big, big + 1000, big + 1000, big + 10));
  EXPECT_EQ(estimator.estimate()->offset_ns, 995);
}

}  // namespace
}  // namespace vlp::sdk::internal
