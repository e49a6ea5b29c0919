#include "core/yaw_synchronizer.h"

#include <cmath>
#include <algorithm>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vlp {
namespace {

constexpr TimeNs kMs = 1'000'000;

YawSynchronizer make(SyncPolicy policy, SyncConfig config = {}) {
  config.policy = policy;
  auto s = YawSynchronizer::create(config);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  return std::move(s).value();
}

TEST(SyncPolicyTest, ParsesAndPrintsEveryPolicy) {
  for (SyncPolicy p : {SyncPolicy::kFilter, SyncPolicy::kLatest, SyncPolicy::kInterpolate}) {
    auto parsed = parse_sync_policy(to_string(p));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, p);
  }
  auto bad = parse_sync_policy("nearest");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("nearest"), std::string::npos);
}

TEST(YawSynchronizerTest, RejectsBadConfigNamingTheField) {
  SyncConfig c;
  c.filter_min_interval_ns = 50 * kMs;
  c.filter_max_interval_ns = 10 * kMs;
  auto s = YawSynchronizer::create(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("filter_max_interval_ns"), std::string::npos);
}

TEST(YawSynchronizerTest, RejectsNonFiniteAndBackwardsSamples) {
  auto s = make(SyncPolicy::kLatest);
  EXPECT_TRUE(s.push_yaw({100 * kMs, 0.1}));
  Status nan = s.push_yaw({110 * kMs, std::nan("")});
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.error().code, ErrorCode::kInvalidArgument);
  Status inf = s.push_yaw({110 * kMs, INFINITY});
  EXPECT_FALSE(inf.ok());
  Status back = s.push_yaw({90 * kMs, 0.2});
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  EXPECT_NE(back.error().message.find("90000000"), std::string::npos);
  EXPECT_EQ(s.history_size(), 1u);
}

TEST(YawSynchronizerTest, LatestTakesTheNewestSampleAtOrBeforeTheExposure) {
  auto s = make(SyncPolicy::kLatest);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.10}));
  ASSERT_TRUE(s.push_yaw({110 * kMs, 0.20}));
  // The stream has not passed 125 ms yet: a sample at 120 ms may still come.
  EXPECT_TRUE(s.request(7, 125 * kMs).empty());
  ASSERT_TRUE(s.push_yaw({130 * kMs, 0.40}));
  auto r = s.take_ready();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].key, 7u);
  ASSERT_TRUE(r[0].match);
  EXPECT_DOUBLE_EQ(r[0].match->yaw_rad, 0.20);  // not the newer 0.40: it was taken after the exposure
  EXPECT_EQ(r[0].match->gap_ns, 15 * kMs);
  EXPECT_EQ(r[0].match->method, SyncMethod::kLatest);
  EXPECT_NEAR(r[0].match->yaw_rate_rad_per_s, 10.0, 1e-9);
}

TEST(YawSynchronizerTest, LatestRefusesAStaleSample) {
  auto s = make(SyncPolicy::kLatest);
  ASSERT_TRUE(s.push_yaw({0, 0.0}));
  ASSERT_TRUE(s.push_yaw({100 * kMs, 1.0}));
  auto r = s.request(1, 60 * kMs);  // the sample before is 60 ms old, max_hold_ns is 50
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].match);
  EXPECT_EQ(r[0].failure, SyncFailure::kOutsideInterval);
  EXPECT_NE(r[0].message.find("max_hold_ns"), std::string::npos);
}

TEST(YawSynchronizerTest, WithoutYawAFrameFailsOnceItsWaitRunsOut) {
  auto s = make(SyncPolicy::kLatest);
  EXPECT_TRUE(s.request(1, 10 * kMs).empty());
  const SyncConfig c;
  EXPECT_TRUE(s.expire(10 * kMs + c.max_wait_ns - 1).empty());
  auto r = s.expire(10 * kMs + c.max_wait_ns);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].match);
  EXPECT_EQ(r[0].failure, SyncFailure::kNoYaw);
}

TEST(YawSynchronizerTest, SigmaGrowsWithGap) {
  auto s = make(SyncPolicy::kLatest);
  ASSERT_TRUE(s.push_yaw({0, 0.0}));
  ASSERT_TRUE(s.push_yaw({10 * kMs, 0.01}));  // 1 rad/s
  ASSERT_TRUE(s.push_yaw({70 * kMs, 0.07}));
  auto near = s.request(1, 11 * kMs);
  auto far = s.request(2, 60 * kMs);
  ASSERT_TRUE(near[0].match && far[0].match);
  const SyncConfig c;
  EXPECT_NEAR(near[0].match->yaw_sigma_rad,
              std::hypot(c.yaw_sensor_sigma_rad, (1.0 + c.yaw_rate_uncertainty_rad_per_s) * 0.001), 1e-12);
  EXPECT_NEAR(far[0].match->yaw_sigma_rad,
              std::hypot(c.yaw_sensor_sigma_rad, (1.0 + c.yaw_rate_uncertainty_rad_per_s) * 0.050), 1e-12);
}

TEST(YawSynchronizerTest, FilterPicksNearestSampleOnEitherSide) {
  auto s = make(SyncPolicy::kFilter);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.1}));
  EXPECT_TRUE(s.request(1, 108 * kMs).empty());  // a closer sample may still come
  ASSERT_TRUE(s.push_yaw({110 * kMs, 0.2}));
  auto r = s.take_ready();
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(r[0].match);
  EXPECT_DOUBLE_EQ(r[0].match->yaw_rad, 0.2);
  EXPECT_EQ(r[0].match->gap_ns, 2 * kMs);
  EXPECT_EQ(r[0].match->method, SyncMethod::kNearest);

  auto r2 = s.request(2, 103 * kMs);  // both neighbours known: decided at once
  ASSERT_EQ(r2.size(), 1u);
  ASSERT_TRUE(r2[0].match);
  EXPECT_DOUBLE_EQ(r2[0].match->yaw_rad, 0.1);
  EXPECT_EQ(r2[0].match->gap_ns, 3 * kMs);
}

TEST(YawSynchronizerTest, FilterRejectsSamplesBeyondIntervalAndWidens) {
  SyncConfig c;
  c.filter_initial_interval_ns = 10 * kMs;
  c.filter_min_interval_ns = 5 * kMs;
  c.filter_max_interval_ns = 40 * kMs;
  c.filter_widen_factor = 2.0;
  auto s = make(SyncPolicy::kFilter, c);
  // Sparse yaw: 50 ms apart, every frame exposed 25 ms from both.
  ASSERT_TRUE(s.push_yaw({0, 0.0}));
  ASSERT_TRUE(s.push_yaw({50 * kMs, 0.0}));
  auto r = s.request(1, 25 * kMs);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].match);
  EXPECT_EQ(r[0].failure, SyncFailure::kOutsideInterval);
  EXPECT_NE(r[0].message.find("25000000 ns"), std::string::npos);
  EXPECT_EQ(s.filter_interval_ns(), 20 * kMs);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.0}));
  EXPECT_FALSE(s.request(2, 75 * kMs)[0].match);
  EXPECT_EQ(s.filter_interval_ns(), 40 * kMs);
  // Now wide enough: the stalled robot gets fixes again.
  ASSERT_TRUE(s.push_yaw({150 * kMs, 0.0}));
  auto ok = s.request(3, 125 * kMs);
  ASSERT_TRUE(ok[0].match);
  EXPECT_EQ(ok[0].match->gap_ns, 25 * kMs);
  // Never beyond the maximum.
  ASSERT_TRUE(s.push_yaw({300 * kMs, 0.0}));
  EXPECT_FALSE(s.request(4, 225 * kMs)[0].match);
  EXPECT_EQ(s.filter_interval_ns(), 40 * kMs);
}

TEST(YawSynchronizerTest, FilterNarrowsWhileMatchesFlow) {
  SyncConfig c;
  c.filter_initial_interval_ns = 80 * kMs;
  c.filter_min_interval_ns = 5 * kMs;
  c.filter_max_interval_ns = 100 * kMs;
  auto s = make(SyncPolicy::kFilter, c);
  for (int i = 0; i <= 40; ++i) ASSERT_TRUE(s.push_yaw({i * 10 * kMs, 0.0}));
  for (int i = 0; i < 30; ++i) {
    auto r = s.request(static_cast<FrameKey>(i), i * 10 * kMs + 1 * kMs);  // 1 ms gap
    ASSERT_TRUE(r[0].match);
  }
  // Converges to the floor: margin 2 x 1 ms is below the 5 ms minimum.
  EXPECT_EQ(s.filter_interval_ns(), 5 * kMs);
}

TEST(YawSynchronizerTest, FilterDecidesWithTheSamplesAtHandOnceTheWaitRunsOut) {
  SyncConfig c;
  c.filter_initial_interval_ns = 10 * kMs;
  auto s = make(SyncPolicy::kFilter, c);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.3}));
  EXPECT_TRUE(s.request(1, 104 * kMs).empty());
  EXPECT_TRUE(s.expire(104 * kMs + c.max_wait_ns - 1).empty());  // a nearer sample may still come
  auto r = s.expire(104 * kMs + c.max_wait_ns);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(r[0].match);
  EXPECT_EQ(r[0].match->gap_ns, 4 * kMs);
}

TEST(YawSynchronizerTest, InterpolatesBetweenBracketingSamples) {
  auto s = make(SyncPolicy::kInterpolate);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.10}));
  EXPECT_TRUE(s.request(1, 102500000).empty());
  ASSERT_TRUE(s.push_yaw({110 * kMs, 0.20}));
  auto r = s.take_ready();
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(r[0].match);
  EXPECT_NEAR(r[0].match->yaw_rad, 0.125, 1e-12);
  EXPECT_EQ(r[0].match->gap_ns, 10 * kMs);
  EXPECT_EQ(r[0].match->method, SyncMethod::kInterpolated);
  EXPECT_NEAR(r[0].match->yaw_rate_rad_per_s, 10.0, 1e-9);
  const SyncConfig c;
  EXPECT_NEAR(r[0].match->yaw_sigma_rad,
              std::hypot(c.yaw_sensor_sigma_rad, 0.5 * c.max_yaw_accel_rad_per_s2 * 0.0025 * 0.0075), 1e-12);
}

TEST(YawSynchronizerTest, InterpolationUnwrapsAcrossPi) {
  auto s = make(SyncPolicy::kInterpolate);
  const double pi = std::numbers::pi;
  ASSERT_TRUE(s.push_yaw({0, pi - 0.1}));
  ASSERT_TRUE(s.push_yaw({10 * kMs, -pi + 0.1}));  // turned +0.2 rad through +pi
  auto mid = s.request(1, 5 * kMs);
  ASSERT_TRUE(mid[0].match);
  EXPECT_NEAR(std::abs(mid[0].match->yaw_rad), pi, 1e-9);
  auto quarter = s.request(2, 7500000);
  ASSERT_TRUE(quarter[0].match);
  EXPECT_NEAR(quarter[0].match->yaw_rad, -pi + 0.05, 1e-9);
  EXPECT_NEAR(quarter[0].match->yaw_rate_rad_per_s, 20.0, 1e-9);
  ASSERT_TRUE(s.yaw_at(2500000));
  EXPECT_NEAR(*s.yaw_at(2500000), pi - 0.05, 1e-9);
}

TEST(YawSynchronizerTest, InterpolateNeverExtrapolatesWhenTheWaitRunsOut) {
  SyncConfig c;
  c.max_wait_ns = 100 * kMs;
  auto s = make(SyncPolicy::kInterpolate, c);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.4}));
  EXPECT_TRUE(s.request(1, 120 * kMs).empty());
  EXPECT_TRUE(s.expire(219 * kMs).empty());
  auto r = s.expire(220 * kMs);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].match);
  EXPECT_EQ(r[0].failure, SyncFailure::kNoSampleAfter);
  EXPECT_NE(r[0].message.find("extrapolation"), std::string::npos);
}

TEST(YawSynchronizerTest, InterpolateRefusesAGapThatMayHideATurn) {
  auto s = make(SyncPolicy::kInterpolate);
  // The robot stood still, drove off turning, and the samples in between
  // were lost: a straight line across the gap would be a guess.
  ASSERT_TRUE(s.push_yaw({0, 0.0}));
  ASSERT_TRUE(s.push_yaw({150 * kMs, 1.2}));
  auto r = s.request(1, 20 * kMs);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].match);
  EXPECT_EQ(r[0].failure, SyncFailure::kGapTooWide);
  EXPECT_NE(r[0].message.find("20000000 ns before and 130000000 ns after"), std::string::npos) << r[0].message;
  // Within max_bracket_ns the same robot is interpolated.
  ASSERT_TRUE(s.push_yaw({250 * kMs, 1.3}));
  auto ok = s.request(2, 200 * kMs);
  ASSERT_TRUE(ok[0].match);
  EXPECT_NEAR(ok[0].match->yaw_rad, 1.25, 1e-12);
}

TEST(YawSynchronizerTest, NoSampleBeforeTheExposureSaysWhy) {
  auto s = make(SyncPolicy::kInterpolate);
  ASSERT_TRUE(s.push_yaw({100 * kMs, 0.0}));
  auto r = s.request(1, 50 * kMs);  // e.g. a frame queued across a reconnect
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].match);
  EXPECT_EQ(r[0].failure, SyncFailure::kNoSampleBefore);
  EXPECT_NE(r[0].message.find("starts 50000000 ns after"), std::string::npos) << r[0].message;

  SyncConfig c;
  c.max_history = 4;
  auto pruned = make(SyncPolicy::kInterpolate, c);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(pruned.push_yaw({i * kMs, 0.0}));
  auto old = pruned.request(2, 1 * kMs);
  ASSERT_EQ(old.size(), 1u);
  EXPECT_EQ(old[0].failure, SyncFailure::kNoSampleBefore);
  EXPECT_NE(old[0].message.find("reaches back only to t_ns 6000000"), std::string::npos) << old[0].message;
}

// The rule of issue 12: the same samples and frames give the same matches
// whether the frames were requested before, between or after the samples
// that decide them arrived.
TEST(YawSynchronizerTest, MatchesDoNotDependOnArrivalOrder) {
  std::vector<YawSample> yaw;
  for (int i = 0; i < 60; ++i) {
    if (i >= 20 && i < 32) continue;  // a 130 ms gap in the stream
    yaw.push_back({i * 10 * kMs + 3 * kMs, 0.02 * i * i * 0.01});
  }
  std::vector<TimeNs> exposures;
  for (int k = 0; k < 40; ++k) exposures.push_back(k * 14 * kMs + 1 * kMs);
  for (SyncPolicy policy : {SyncPolicy::kInterpolate, SyncPolicy::kFilter, SyncPolicy::kLatest}) {
    std::vector<std::vector<SyncResult>> runs;
    for (int interleave : {0, 1, 3, 1000}) {  // samples pushed per request (1000: all first)
      auto s = make(policy);
      std::vector<SyncResult> out;
      std::size_t next = 0;
      auto push = [&](std::size_t n) {
        for (std::size_t j = 0; j < n && next < yaw.size(); ++j, ++next) {
          ASSERT_TRUE(s.push_yaw(yaw[next]));
          for (SyncResult& r : s.take_ready()) out.push_back(std::move(r));
        }
      };
      if (interleave == 1000) push(yaw.size());
      for (std::size_t k = 0; k < exposures.size(); ++k) {
        for (SyncResult& r : s.request(k, exposures[k])) out.push_back(std::move(r));
        push(static_cast<std::size_t>(interleave));
      }
      push(yaw.size());
      for (SyncResult& r : s.expire(10'000 * kMs)) out.push_back(std::move(r));
      ASSERT_EQ(out.size(), exposures.size());
      runs.push_back(std::move(out));
    }
    for (std::size_t run = 1; run < runs.size(); ++run) {
      for (std::size_t k = 0; k < exposures.size(); ++k) {
        const SyncResult& a = runs[0][k];
        const SyncResult& b = runs[run][k];
        SCOPED_TRACE(std::string(to_string(policy)) + " run " + std::to_string(run) + " frame " + std::to_string(k));
        ASSERT_EQ(a.key, b.key);
        ASSERT_EQ(a.match.has_value(), b.match.has_value());
        if (!a.match) {
          EXPECT_EQ(a.failure, b.failure);
          continue;
        }
        EXPECT_EQ(a.match->yaw_rad, b.match->yaw_rad);
        EXPECT_EQ(a.match->yaw_sigma_rad, b.match->yaw_sigma_rad);
        EXPECT_EQ(a.match->gap_ns, b.match->gap_ns);
      }
    }
    // The gap is refused, not bridged.
    const std::vector<SyncResult>& r = runs[0];
    EXPECT_TRUE(std::any_of(r.begin(), r.end(), [](const SyncResult& x) { return !x.match; }));
  }
}

TEST(YawSynchronizerTest, ReleasesInRequestOrder) {
  auto s = make(SyncPolicy::kInterpolate);
  ASSERT_TRUE(s.push_yaw({0, 0.0}));
  EXPECT_TRUE(s.request(1, 30 * kMs).empty());  // waits for a later sample
  EXPECT_TRUE(s.request(2, 5 * kMs).empty());   // decidable, but behind frame 1
  ASSERT_TRUE(s.push_yaw({10 * kMs, 0.1}));
  EXPECT_TRUE(s.take_ready().empty());
  ASSERT_TRUE(s.push_yaw({40 * kMs, 0.4}));
  auto r = s.take_ready();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].key, 1u);
  EXPECT_EQ(r[1].key, 2u);
  EXPECT_NEAR(r[1].match->yaw_rad, 0.05, 1e-12);
}

TEST(YawSynchronizerTest, PendingFramesAndHistoryAreBounded) {
  SyncConfig c;
  c.max_pending = 3;
  c.max_history = 4;
  auto s = make(SyncPolicy::kInterpolate, c);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(s.push_yaw({i * kMs, 0.0}));
  EXPECT_EQ(s.history_size(), 4u);
  std::size_t released = 0;
  for (FrameKey k = 0; k < 5; ++k) {
    auto r = s.request(k, 100 * kMs);
    for (const SyncResult& x : r) {
      EXPECT_EQ(x.failure, SyncFailure::kQueueFull);
      EXPECT_FALSE(x.match);
    }
    released += r.size();
    EXPECT_LE(s.pending(), 3u);
  }
  EXPECT_EQ(released, 2u);
}

}  // namespace
}  // namespace vlp
