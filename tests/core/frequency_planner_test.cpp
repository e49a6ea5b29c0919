#include "core/frequency_planner.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vlp {
namespace {

constexpr double kPaperLineTimeS = 29.036e-6;

TEST(FrequencyPlanner, ReproducesTheCalibrationPapersTable1) {
  const auto plan = plan_frequencies(4, 1500.0, 5000.0, kPaperLineTimeS);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_THAT(plan->period_rows, ::testing::ElementsAre(22, 17, 12, 7));
  ASSERT_EQ(plan->frequencies_hz.size(), 4u);
  const double table_hz[4] = {1565.4, 2025.8, 2869.9, 4919.8};
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(plan->frequencies_hz[i], 1.0 / (plan->period_rows[i] * kPaperLineTimeS));
    // The table rounds the period to 0.1 us before inverting it.
    EXPECT_NEAR(plan->frequencies_hz[i], table_hz[i], 0.25) << i;
  }
  EXPECT_EQ(plan->min_separation_rows, 5);
  // The smallest gap in Hz is between the two longest periods, 22 and 17 rows.
  EXPECT_DOUBLE_EQ(plan->min_separation_hz, 1.0 / (17 * kPaperLineTimeS) - 1.0 / (22 * kPaperLineTimeS));
}

TEST(FrequencyPlanner, SpreadsUnevenRemaindersAndKeepsTheBestMinimumGap) {
  // Rows 7..22 (span 15) in 3 gaps of 5 fit exactly; in 4 gaps, 15/4 = 3.75:
  // the best minimum is 3 and the gaps are a mix of 3 and 4.
  const auto plan = plan_frequencies(5, 1500.0, 5000.0, kPaperLineTimeS);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->period_rows.front(), 22);
  EXPECT_EQ(plan->period_rows.back(), 7);
  EXPECT_EQ(plan->min_separation_rows, 3);
  for (std::size_t i = 1; i < plan->period_rows.size(); ++i) {
    const int gap = plan->period_rows[i - 1] - plan->period_rows[i];
    EXPECT_TRUE(gap == 3 || gap == 4) << gap;
  }
}

TEST(FrequencyPlanner, UsesEveryPeriodWhenAsked) {
  const auto plan = plan_frequencies(16, 1500.0, 5000.0, kPaperLineTimeS);
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(plan->min_separation_rows, 1);
  EXPECT_EQ(plan->period_rows.size(), 16u);
}

TEST(FrequencyPlanner, RangeBoundsThatAreExactRowFrequenciesAreIncluded) {
  const double line_time_s = 2e-5;
  // 1 / (10 * 20 us) = 5000 Hz and 1 / (40 * 20 us) = 1250 Hz exactly.
  const auto plan = plan_frequencies(4, 1250.0, 5000.0, line_time_s);
  ASSERT_TRUE(plan.ok());
  EXPECT_THAT(plan->period_rows, ::testing::ElementsAre(40, 30, 20, 10));
}

TEST(FrequencyPlanner, OneFrequencyTakesTheMiddleOfTheRange) {
  const auto plan = plan_frequencies(1, 1500.0, 5000.0, kPaperLineTimeS);
  ASSERT_TRUE(plan.ok());
  EXPECT_THAT(plan->period_rows, ::testing::ElementsAre(14));
  EXPECT_EQ(plan->min_separation_rows, 0);
  EXPECT_EQ(plan->min_separation_hz, 0.0);
}

TEST(FrequencyPlanner, RejectsWhatDoesNotFit) {
  const auto too_many = plan_frequencies(17, 1500.0, 5000.0, kPaperLineTimeS);
  ASSERT_FALSE(too_many.ok());
  EXPECT_EQ(too_many.error().code, ErrorCode::kNoSolution);
  EXPECT_NE(too_many.error().message.find("only 16"), std::string::npos) << too_many.error().message;
  // Above 1 / (2 * line time) there are no stripes at all.
  const auto nyquist = plan_frequencies(1, 20000.0, 25000.0, kPaperLineTimeS);
  ASSERT_FALSE(nyquist.ok());
  EXPECT_EQ(nyquist.error().code, ErrorCode::kNoSolution);
}

TEST(FrequencyPlanner, RejectsBadArguments) {
  EXPECT_FALSE(plan_frequencies(0, 1500.0, 5000.0, kPaperLineTimeS).ok());
  EXPECT_FALSE(plan_frequencies(kMaxPlannedFrequencies + 1, 1500.0, 5000.0, kPaperLineTimeS).ok());
  EXPECT_FALSE(plan_frequencies(4, 5000.0, 1500.0, kPaperLineTimeS).ok());
  EXPECT_FALSE(plan_frequencies(4, NAN, 5000.0, kPaperLineTimeS).ok());
  const auto bad_line = plan_frequencies(4, 1500.0, 5000.0, 0.0);
  ASSERT_FALSE(bad_line.ok());
  EXPECT_NE(bad_line.error().message.find("line_time_s"), std::string::npos);
}

TEST(SeparatingTolerance, IsHalfTheSmallestGap) {
  const auto plan = plan_frequencies(4, 1500.0, 5000.0, kPaperLineTimeS);
  ASSERT_TRUE(plan.ok());
  const auto tol = separating_tolerance_hz(*plan);
  ASSERT_TRUE(tol.ok());
  EXPECT_DOUBLE_EQ(*tol, 0.5 * plan->min_separation_hz);
  // Every planned frequency's window contains no other.
  for (double f : plan->frequencies_hz) {
    for (double g : plan->frequencies_hz) {
      if (f != g) {
        EXPECT_GE(std::abs(f - g), 2.0 * *tol);
      }
    }
  }
  const double unsorted[] = {3000.0, 1000.0, 3100.0};
  EXPECT_DOUBLE_EQ(*separating_tolerance_hz(unsorted), 50.0);
  const double twice[] = {1000.0, 1000.0};
  EXPECT_FALSE(separating_tolerance_hz(twice).ok());
  const double one[] = {1000.0};
  EXPECT_FALSE(separating_tolerance_hz(one).ok());
}

TEST(SeparatingTolerance, ForAMapCountsOnlyLedsInOneView) {
  LedMap map{"b",
             {Led{1, 1000.0, Eigen::Vector3d(0, 0, 3), 0.1}, Led{2, 1100.0, Eigen::Vector3d(2, 0, 3), 0.1},
              Led{3, 1010.0, Eigen::Vector3d(20, 0, 3), 0.1}}};
  const auto tol = separating_tolerance_hz(map, 6.0, 200.0);
  ASSERT_TRUE(tol.ok());
  EXPECT_DOUBLE_EQ(*tol, 50.0);  // LED 3 is out of view of LED 1
  EXPECT_DOUBLE_EQ(*separating_tolerance_hz(map, 1.0, 200.0), 200.0);
  map.leds[1].frequency_hz = 1000.0;
  EXPECT_FALSE(separating_tolerance_hz(map, 6.0, 200.0).ok());
}

}  // namespace
}  // namespace vlp
