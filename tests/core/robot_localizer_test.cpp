#include "core/robot_localizer.h"

#include <cmath>
#include <memory>
#include <algorithm>
#include <numbers>
#include <variant>
#include <string>

#include <gtest/gtest.h>

#include "tests/core/paper_camera.h"

#include "core/solver_common.h"

namespace vlp {
namespace {

constexpr TimeNs kMs = 1'000'000;

CameraModel test_camera() { return test::paper_camera(); }
Mount test_mount() { return test::paper_mount(); }

std::shared_ptr<const LedMap> test_map() {
  auto map = std::make_shared<LedMap>();
  map->building = "test";
  map->leds = {Led{1, 1565.4, Eigen::Vector3d(1.20, 1.35, 2.73), 0.15},
               Led{2, 2500.0, Eigen::Vector3d(1.80, 1.10, 2.73), 0.15},
               Led{3, 3600.0, Eigen::Vector3d(6.00, 1.35, 2.73), 0.15}};
  return map;
}

// Truth: a circle of radius v/w through (1.0, 1.0) heading +x at t = 0.
struct Motion {
  double v_mps = 0.0;
  double w_rad_per_s = 0.0;
  Pose2 at(TimeNs t_ns) const {
    const double t = ns_to_s(t_ns);
    const double th = w_rad_per_s * t;
    if (std::abs(w_rad_per_s) < 1e-12) return Pose2{1.0 + v_mps * t, 1.0, 0.0, 0.0};
    const double r = v_mps / w_rad_per_s;
    return Pose2{1.0 + r * std::sin(th), 1.0 + r * (1.0 - std::cos(th)), 0.0, wrap_angle_rad(th)};
  }
};

// What the decoder would report for `led` in the frame starting at t_ns: the
// disc rendered with the pose at its own row's exposure instant.
DecodedLight observe(const Led& led, const Motion& motion, TimeNs t_ns) {
  const CameraModel camera = test_camera();
  TimeNs t_exposure = t_ns;
  std::optional<PredictedObservation> p;
  for (int i = 0; i < 4; ++i) {
    p = predict_observation(camera, test_mount(), motion.at(t_exposure), led);
    EXPECT_TRUE(p.has_value());
    t_exposure = t_ns + s_to_ns(camera.row_mid_exposure_s(p->centre_px.y()));
  }
  DecodedLight l;
  l.detection.kind = LightKind::kModulated;
  l.detection.u_px = p->centre_px.x();
  l.detection.v_px = p->centre_px.y();
  l.detection.diameter_px = p->diameter_px;
  l.detection.centre_sigma_px = 0.05;
  l.detection.diameter_sigma_px = 0.1;
  l.detection.frequency_hz = led.frequency_hz;
  l.detection.frequency_sigma_hz = 1.0;
  l.detection.confidence = 1.0;
  return l;
}

// The frame's lights as decode_lights would give them: not yet identified.
FrameLights frame_with(const std::vector<std::uint32_t>& ids, const Motion& motion, TimeNs t_ns, const LedMap& map) {
  FrameLights f;
  f.t_ns = t_ns;
  for (std::uint32_t id : ids) f.lights.push_back(observe(*map.find(id), motion, t_ns));
  return f;
}

class RobotLocalizerTest : public ::testing::Test {
 protected:
  void make(SyncPolicy policy = SyncPolicy::kInterpolate, bool bias = true) {
    LocalizerConfig c;
    c.camera = test_camera();
    c.mount = test_mount();
    c.sync.policy = policy;
    c.yaw_bias.enabled = bias;
    auto l = RobotLocalizer::create(c, map_);
    ASSERT_TRUE(l.ok()) << l.error().message;
    localizer_.emplace(std::move(l).value());
  }
  // Feeds yaw (5 ms) and odometry (10 ms) of `motion` from t0 to t1, with the
  // yaw sensor off by yaw_bias_rad.
  void sensors(const Motion& motion, TimeNs t0, TimeNs t1, double yaw_bias_rad = 0.0, bool odom = true) {
    for (TimeNs t = t0; t <= t1; t += 5 * kMs) {
      const Pose2 p = motion.at(t);
      ASSERT_TRUE(localizer_->add_yaw({t, p.yaw_rad + yaw_bias_rad}));
      if (odom && (t / (5 * kMs)) % 2 == 0) {
        ASSERT_TRUE(localizer_->add_odometry({t, p, motion.v_mps, motion.w_rad_per_s}));
      }
    }
  }
  std::vector<LocalizerOutput> frame(const std::vector<std::uint32_t>& ids, const Motion& motion, TimeNs t_ns) {
    auto key = localizer_->add_frame(frame_with(ids, motion, t_ns, *map_));
    EXPECT_TRUE(key.ok());
    return localizer_->take_outputs();
  }

  std::shared_ptr<const LedMap> map_ = test_map();
  std::optional<RobotLocalizer> localizer_;
};

TEST_F(RobotLocalizerTest, SingleLedFixOfStandingRobot) {
  make();
  const Motion still;
  sensors(still, 0, 100 * kMs);
  auto out = frame({1}, still, 40 * kMs);
  ASSERT_EQ(out.size(), 1u);
  const Fix* fix = out[0].fix();
  ASSERT_NE(fix, nullptr) << out[0].no_fix()->message;
  EXPECT_EQ(fix->source, FixSource::kVlp);
  EXPECT_EQ(fix->led_ids, std::vector<std::uint32_t>{1});
  EXPECT_FALSE(fix->yaw_estimated);
  EXPECT_EQ(fix->sync_gap_ns, 5 * kMs);  // interpolated between 5 ms samples
  EXPECT_NEAR(fix->pose.x_m, 1.0, 1e-4);
  EXPECT_NEAR(fix->pose.y_m, 1.0, 1e-4);
  EXPECT_LT(fix->covariance(0, 0), 1e-4);
}

TEST_F(RobotLocalizerTest, TwoLedsSolveYawAndEstimateSensorBias) {
  make(SyncPolicy::kInterpolate, true);
  const Motion still;
  const double bias = 0.02;
  sensors(still, 0, 1000 * kMs, bias);
  for (int i = 0; i < 5; ++i) {
    auto out = frame({1, 2}, still, (100 + 33 * i) * kMs);
    ASSERT_EQ(out.size(), 1u);
    const Fix* fix = out[0].fix();
    ASSERT_NE(fix, nullptr) << out[0].no_fix()->message;
    EXPECT_TRUE(fix->yaw_estimated);
    EXPECT_EQ(fix->led_ids.size(), 2u);
    EXPECT_NEAR(fix->pose.x_m, 1.0, 2e-3);
    EXPECT_NEAR(fix->pose.yaw_rad, 0.0, 2e-3);
  }
  ASSERT_TRUE(localizer_->yaw_bias_rad());
  EXPECT_NEAR(*localizer_->yaw_bias_rad(), bias, 2e-3);
  // A single LED now gets the corrected yaw: without it, 0.02 rad over the
  // ~0.4 m lever arm would move the fix by ~8 mm.
  auto out = frame({1}, still, 500 * kMs);
  const Fix* fix = out[0].fix();
  ASSERT_NE(fix, nullptr);
  EXPECT_NEAR(fix->pose.x_m, 1.0, 1.5e-3);
  EXPECT_NEAR(fix->pose.y_m, 1.0, 1.5e-3);
}

TEST_F(RobotLocalizerTest, RollingShutterMovingRobotReportsPoseAtFrameTime) {
  make();
  const Motion arc{0.8, 1.0};
  sensors(arc, 0, 200 * kMs);
  auto out = frame({1}, arc, 50 * kMs);
  ASSERT_EQ(out.size(), 1u);
  const Fix* fix = out[0].fix();
  ASSERT_NE(fix, nullptr) << out[0].no_fix()->message;
  const Pose2 truth = arc.at(50 * kMs);
  // Row ~900 is exposed ~18 ms after t_ns: 14 mm of travel if ignored.
  EXPECT_NEAR(fix->pose.x_m, truth.x_m, 5e-4);
  EXPECT_NEAR(fix->pose.y_m, truth.y_m, 5e-4);
  EXPECT_NEAR(fix->pose.yaw_rad, truth.yaw_rad, 1e-3);
}

TEST_F(RobotLocalizerTest, OdometryCarriesThroughOutageAndFixReturns) {
  make();
  const Motion line{0.5, 0.0};
  sensors(line, 0, 1000 * kMs);
  auto first = frame({1}, line, 0);
  ASSERT_TRUE(first[0].fix() && first[0].fix()->source == FixSource::kVlp);
  double last_var = 0.0;
  for (TimeNs t = 100 * kMs; t <= 500 * kMs; t += 100 * kMs) {
    auto out = frame({}, line, t);
    ASSERT_EQ(out.size(), 1u);
    const Fix* fix = out[0].fix();
    ASSERT_NE(fix, nullptr);
    EXPECT_EQ(fix->source, FixSource::kOdom);
    ASSERT_TRUE(fix->vlp_miss);
    EXPECT_EQ(fix->vlp_miss->reason, NoFixReason::kNoLed);
    EXPECT_NEAR(fix->pose.x_m, line.at(t).x_m, 1e-3);
    EXPECT_NEAR(fix->pose.y_m, 1.0, 1e-3);
    EXPECT_GT(fix->covariance(0, 0), last_var);  // grows with distance
    last_var = fix->covariance(0, 0);
  }
  auto back = frame({2}, line, 600 * kMs);
  ASSERT_TRUE(back[0].fix());
  EXPECT_EQ(back[0].fix()->source, FixSource::kVlp);
  EXPECT_NEAR(back[0].fix()->pose.x_m, line.at(600 * kMs).x_m, 1e-3);
}

TEST_F(RobotLocalizerTest, ReasonsWhenThereIsNoFix) {
  make(SyncPolicy::kLatest);
  const Motion still;
  // No yaw at all: once the wait has run out a single LED cannot be solved,
  // and there is nothing to carry.
  EXPECT_TRUE(frame({1}, still, 10 * kMs).empty());
  auto no_yaw = localizer_->expire(10 * kMs + 1000 * kMs);
  ASSERT_EQ(no_yaw.size(), 1u);
  ASSERT_TRUE(no_yaw[0].no_fix());
  EXPECT_EQ(no_yaw[0].no_fix()->reason, NoFixReason::kNoYaw);

  sensors(still, 1100 * kMs, 1300 * kMs);
  // A modulated light at a frequency the map does not have.
  FrameLights unknown = frame_with({1}, still, 1200 * kMs, *map_);
  unknown.lights[0].detection.frequency_hz = 9000.0;
  ASSERT_TRUE(localizer_->add_frame(unknown));
  auto out = localizer_->take_outputs();
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0].no_fix());
  EXPECT_EQ(out[0].no_fix()->reason, NoFixReason::kUnknownLed);

  localizer_->set_map(nullptr);
  auto no_map = frame({}, still, 1210 * kMs);
  ASSERT_EQ(no_map.size(), 1u);
  ASSERT_TRUE(no_map[0].no_fix());
  EXPECT_EQ(no_map[0].no_fix()->reason, NoFixReason::kNoMap);
}

TEST_F(RobotLocalizerTest, InterpolateWaitsForYawThenRefusesToExtrapolate) {
  make(SyncPolicy::kInterpolate);
  const Motion still;
  sensors(still, 0, 30 * kMs);
  EXPECT_TRUE(frame({1}, still, 40 * kMs).empty());  // waits for a later sample
  EXPECT_EQ(localizer_->pending(), 1u);
  EXPECT_TRUE(localizer_->expire(40 * kMs + 200 * kMs).empty());  // within max_wait_ns of its rows
  auto out = localizer_->expire(40 * kMs + 400 * kMs);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<NoFix>(out[0].result));
  const NoFix& miss = std::get<NoFix>(out[0].result);
  EXPECT_EQ(miss.reason, NoFixReason::kNoYaw);
  EXPECT_NE(miss.message.find("extrapolation"), std::string::npos) << miss.message;
}

TEST_F(RobotLocalizerTest, AFrameWaitsForOdometryPastItsRows) {
  make();
  const Motion line{0.5, 0.0};
  // Yaw to 200 ms, odometry only to 30 ms: the frame at 40 ms (rows exposed
  // until ~60 ms) must not be solved with odometry extrapolated past 30 ms.
  for (TimeNs t = 0; t <= 200 * kMs; t += 5 * kMs) ASSERT_TRUE(localizer_->add_yaw({t, 0.0}));
  for (TimeNs t = 0; t <= 30 * kMs; t += 10 * kMs)
    ASSERT_TRUE(localizer_->add_odometry({t, line.at(t), line.v_mps, 0.0}));
  EXPECT_TRUE(frame({1}, line, 40 * kMs).empty());
  for (TimeNs t = 40 * kMs; t <= 100 * kMs; t += 10 * kMs)
    ASSERT_TRUE(localizer_->add_odometry({t, line.at(t), line.v_mps, 0.0}));
  auto out = localizer_->take_outputs();
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Fix>(out[0].result));
  EXPECT_NEAR(std::get<Fix>(out[0].result).pose.x_m, line.at(40 * kMs).x_m, 5e-4);
}

// Issue 12: one recording, fed with its inputs in different orders and
// batches, gives the same answers to the last bit.
TEST_F(RobotLocalizerTest, AnswersDoNotDependOnArrivalOrder) {
  const Motion arc{0.6, 0.8};
  struct Input {
    TimeNs t_ns;
    int kind;  // 0 yaw, 1 odometry, 2 frame
    std::vector<std::uint32_t> ids;
  };
  std::vector<Input> inputs;
  for (TimeNs t = 0; t <= 1200 * kMs; t += 5 * kMs) inputs.push_back({t, 0, {}});
  for (TimeNs t = 0; t <= 1200 * kMs; t += 20 * kMs) inputs.push_back({t + 1 * kMs, 1, {}});
  const std::vector<std::vector<std::uint32_t>> views = {{1}, {1, 2}, {2}, {}, {1}};
  for (int k = 0; k < 30; ++k) inputs.push_back({(30 + 33 * k) * kMs, 2, views[static_cast<std::size_t>(k) % views.size()]});
  // Frames reach the localizer after their readout, samples at their stamp.
  auto arrival = [](const Input& in) { return in.kind == 2 ? in.t_ns + 32 * kMs : in.t_ns; };
  std::stable_sort(inputs.begin(), inputs.end(), [&](const Input& a, const Input& b) { return arrival(a) < arrival(b); });

  auto run = [&](int order) {
    make();
    std::vector<Input> frames, samples;
    for (const Input& in : inputs) (in.kind == 2 ? frames : samples).push_back(in);
    std::vector<Input> fed;
    if (order == 0) fed = inputs;                      // as a live robot sends them
    if (order == 1) {                                  // samples run ahead (a fast replay)
      fed = samples;
      fed.insert(fed.end(), frames.begin(), frames.end());
      std::stable_sort(fed.begin(), fed.end(), [&](const Input& a, const Input& b) {
        const TimeNs ka = a.kind == 2 ? a.t_ns + 32 * kMs : a.t_ns - 400 * kMs;
        const TimeNs kb = b.kind == 2 ? b.t_ns + 32 * kMs : b.t_ns - 400 * kMs;
        return ka < kb;
      });
    }
    if (order == 2) {                                  // samples held back (batched on board)
      fed = samples;
      fed.insert(fed.end(), frames.begin(), frames.end());
      std::stable_sort(fed.begin(), fed.end(), [&](const Input& a, const Input& b) {
        const TimeNs ka = a.kind == 2 ? a.t_ns : (a.t_ns / (50 * kMs) + 1) * 50 * kMs + 40 * kMs;
        const TimeNs kb = b.kind == 2 ? b.t_ns : (b.t_ns / (50 * kMs) + 1) * 50 * kMs + 40 * kMs;
        return ka < kb;
      });
    }
    std::vector<LocalizerOutput> out;
    auto take = [&](std::vector<LocalizerOutput> o) {
      for (LocalizerOutput& x : o) out.push_back(std::move(x));
    };
    for (const Input& in : fed) {
      const Pose2 p = arc.at(in.t_ns);
      if (in.kind == 0) {
        EXPECT_TRUE(localizer_->add_yaw({in.t_ns, p.yaw_rad}));
      } else if (in.kind == 1) {
        EXPECT_TRUE(localizer_->add_odometry({in.t_ns, p, arc.v_mps, arc.w_rad_per_s}));
      } else {
        EXPECT_TRUE(localizer_->add_frame(frame_with(in.ids, arc, in.t_ns, *map_)));
      }
      take(localizer_->take_outputs());
    }
    take(localizer_->expire(100'000 * kMs));
    return out;
  };
  const std::vector<LocalizerOutput> a = run(0);
  ASSERT_EQ(a.size(), 30u);
  int vlp = 0;
  for (const LocalizerOutput& o : a) {
    vlp += std::holds_alternative<Fix>(o.result) && std::get<Fix>(o.result).source == FixSource::kVlp ? 1 : 0;
  }
  EXPECT_EQ(vlp, 24);
  for (int order : {1, 2}) {
    const std::vector<LocalizerOutput> b = run(order);
    ASSERT_EQ(b.size(), a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      SCOPED_TRACE("order " + std::to_string(order) + " frame " + std::to_string(i));
      ASSERT_EQ(a[i].result.index(), b[i].result.index());
      if (!std::holds_alternative<Fix>(a[i].result)) continue;
      const Fix& fa = std::get<Fix>(a[i].result);
      const Fix& fb = std::get<Fix>(b[i].result);
      EXPECT_EQ(fa.source, fb.source);
      EXPECT_EQ(fa.pose.x_m, fb.pose.x_m);
      EXPECT_EQ(fa.pose.y_m, fb.pose.y_m);
      EXPECT_EQ(fa.pose.yaw_rad, fb.pose.yaw_rad);
      EXPECT_EQ(fa.led_ids, fb.led_ids);
    }
  }
}

TEST_F(RobotLocalizerTest, TheHintIsTheLastFixBeforeTheFrameWithinItsAge) {
  // LED 4 reuses LED 1's frequency 6 m away: only the hint tells them apart.
  auto twins = std::make_shared<LedMap>(*map_);
  twins->leds.push_back(Led{4, 1565.4, Eigen::Vector3d(7.40, 1.35, 2.73), 0.15});
  map_ = twins;
  make();
  const Motion still;
  // Frame A (LED 2) is added and waits for yaw; frame B (LED 1) comes after
  // it, before A is answered. B must still be identified with A's fix.
  for (TimeNs t = 0; t <= 40 * kMs; t += 5 * kMs) ASSERT_TRUE(localizer_->add_yaw({t, 0.0}));
  ASSERT_TRUE(localizer_->add_frame(frame_with({2}, still, 40 * kMs, *map_)));
  ASSERT_TRUE(localizer_->add_frame(frame_with({1}, still, 140 * kMs, *map_)));
  EXPECT_TRUE(localizer_->take_outputs().empty());
  for (TimeNs t = 45 * kMs; t <= 3000 * kMs; t += 5 * kMs) ASSERT_TRUE(localizer_->add_yaw({t, 0.0}));
  auto out = localizer_->take_outputs();
  ASSERT_EQ(out.size(), 2u);
  ASSERT_TRUE(std::holds_alternative<Fix>(out[1].result)) << std::get<NoFix>(out[1].result).message;
  EXPECT_EQ(std::get<Fix>(out[1].result).led_ids, std::vector<std::uint32_t>{1});
  // Past the hint's age (1 s by default) the twin frequency is ambiguous again.
  auto late = frame({1}, still, 2500 * kMs);
  ASSERT_EQ(late.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<NoFix>(late[0].result));
  EXPECT_EQ(std::get<NoFix>(late[0].result).reason, NoFixReason::kAmbiguous);
}

TEST_F(RobotLocalizerTest, HotMapReloadMovesTheFix) {
  make();
  const Motion still;
  sensors(still, 0, 200 * kMs);
  auto before = frame({1}, still, 50 * kMs);
  ASSERT_TRUE(before[0].fix());
  auto moved = std::make_shared<LedMap>(*map_);
  moved->leds[0].position_m.x() += 0.10;  // the LED was re-surveyed 10 cm further
  localizer_->set_map(moved);
  auto after = frame({1}, still, 100 * kMs);  // same image, new map
  ASSERT_TRUE(after[0].fix());
  EXPECT_NEAR(after[0].fix()->pose.x_m - before[0].fix()->pose.x_m, 0.10, 1e-4);
}

TEST_F(RobotLocalizerTest, RejectsFramesOutOfOrder) {
  make();
  const Motion still;
  ASSERT_TRUE(localizer_->add_frame(frame_with({}, still, 100 * kMs, *map_)));
  auto late = localizer_->add_frame(frame_with({}, still, 50 * kMs, *map_));
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.error().code, ErrorCode::kOutOfOrder);
}

TEST(FrameDecoderTest, MergesDuplicateSightingsAndStampsExposure) {
  const CameraModel camera = test_camera();
  const auto map = test_map();
  DecodedLight a;
  a.detection.kind = LightKind::kCutOff;
  a.detection.u_px = 500.0;
  a.detection.v_px = 1000.0;
  a.detection.diameter_px = 60.0;
  DecodedLight b = a;
  b.detection.kind = LightKind::kModulated;
  b.detection.u_px = 502.0;
  b.detection.frequency_hz = 2505.0;
  b.detection.confidence = 0.9;
  b.crop_index = 1;
  const FrameObservation f = assemble_frame(FrameLights{1'000 * kMs, {a, b}, {}}, camera, map.get());
  ASSERT_EQ(f.lights.size(), 1u);
  EXPECT_EQ(f.lights[0].crop_index, 1u);
  EXPECT_EQ(f.lights[0].detection.led_id, std::optional<std::uint32_t>(2));
  EXPECT_EQ(f.lights[0].exposure_t_ns, 1'000 * kMs + s_to_ns(1000.0 * 2e-5 + 2.5e-5));
}

TEST(FrameDecoderTest, TwoLightsClaimingOneLedBothLoseIt) {
  const auto map = test_map();
  DecodedLight a;
  a.detection.kind = LightKind::kModulated;
  a.detection.u_px = 300.0;
  a.detection.v_px = 300.0;
  a.detection.diameter_px = 50.0;
  a.detection.frequency_hz = 1565.0;
  DecodedLight b = a;
  b.detection.u_px = 1300.0;
  b.detection.frequency_hz = 1570.0;
  DecodedLight lamp = a;
  lamp.detection.kind = LightKind::kUnmodulated;
  lamp.detection.u_px = 1800.0;
  const FrameObservation f = assemble_frame(FrameLights{0, {a, b, lamp}, {}}, test_camera(), map.get());
  ASSERT_EQ(f.lights.size(), 3u);
  int ambiguous = 0;
  for (const DecodedLight& l : f.lights) {
    EXPECT_FALSE(l.detection.led_id);
    ambiguous += l.id_outcome == IdOutcome::kAmbiguous ? 1 : 0;
  }
  EXPECT_EQ(ambiguous, 2);
}

}  // namespace
}  // namespace vlp
