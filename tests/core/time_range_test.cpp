// Time stamps from the network cannot make the core's arithmetic overflow:
// the core refuses stamps outside +-2^62 ns, and differences saturate.
#include "core/time_range.h"

#include <limits>

#include <gtest/gtest.h>

#include "core/dead_reckoning.h"
#include "core/yaw_synchronizer.h"

namespace vlp {
namespace {

constexpr TimeNs kMax = std::numeric_limits<TimeNs>::max();
constexpr TimeNs kMin = std::numeric_limits<TimeNs>::min();

TEST(TimeRange, DifferencesAndOffsetsSaturateInsteadOfOverflowing) {
  EXPECT_EQ(elapsed_ns(10, 3), 7);
  EXPECT_EQ(elapsed_ns(kMax, -1), kMax);
  EXPECT_EQ(elapsed_ns(kMin, 1), kMin);
  EXPECT_EQ(elapsed_ns(kMaxAbsTimeNs, -kMaxAbsTimeNs), kMax);
  EXPECT_EQ(offset_ns(kMax, 1), kMax);
  EXPECT_EQ(offset_ns(kMin, -1), kMin);
  EXPECT_EQ(offset_ns(5, -7), -2);
}

TEST(TimeRange, NamesTheRange) {
  EXPECT_TRUE(time_in_range(0));
  EXPECT_TRUE(time_in_range(kMaxAbsTimeNs));
  EXPECT_TRUE(time_in_range(-kMaxAbsTimeNs));
  EXPECT_FALSE(time_in_range(kMaxAbsTimeNs + 1));
  EXPECT_FALSE(time_in_range(kMin));
  const Status s = check_time_range("yaw sample", kMax);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(s.error().message.find(std::to_string(kMax)), std::string::npos) << s.error().message;
}

TEST(TimeRange, YawSynchronizerRefusesStampsOutsideTheRange) {
  auto sync = YawSynchronizer::create(SyncConfig{});
  ASSERT_TRUE(sync.ok());
  const Status huge = sync->push_yaw({kMax, 0.0});
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().code, ErrorCode::kInvalidArgument) << huge.error().message;
  EXPECT_FALSE(sync->push_yaw({kMin, 0.0}).ok());
  EXPECT_TRUE(sync->push_yaw({1'000'000'000, 0.0}).ok());
}

TEST(TimeRange, DeadReckoningRefusesStampsOutsideTheRange) {
  auto odometry = DeadReckoning::create(DeadReckoningConfig{});
  ASSERT_TRUE(odometry.ok());
  OdomSample sample;
  sample.t_ns = kMin;
  const Status s = odometry->add(sample);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument) << s.error().message;
  sample.t_ns = 5;
  EXPECT_TRUE(odometry->add(sample).ok());
}

TEST(TimeRange, AWaitAcrossTheWholeRangeIsDecidedNotWrapped) {
  // A frame at one end of the range and "now" just past the other (the
  // pipeline's robot clock runs on from the newest stamp): 2^63 + 1 ns
  // apart, more than int64 holds. The wait has run out; a wrapped
  // difference (negative) would keep the frame waiting for ever.
  auto sync = YawSynchronizer::create(SyncConfig{});
  ASSERT_TRUE(sync.ok());
  ASSERT_TRUE(sync->push_yaw({-kMaxAbsTimeNs, 0.0}).ok());
  EXPECT_TRUE(sync->request(1, -kMaxAbsTimeNs + 1).empty());
  const std::vector<SyncResult> decided = sync->expire(kMaxAbsTimeNs + 2);
  ASSERT_EQ(decided.size(), 1u);
  EXPECT_EQ(decided[0].key, 1u);
}

}  // namespace
}  // namespace vlp
