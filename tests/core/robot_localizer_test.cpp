#include "core/robot_localizer.h"

#include <cmath>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>

#include "core/solver_common.h"

namespace vlp {
namespace {

constexpr TimeNs kMs = 1'000'000;

CameraModel test_camera() {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = 2e-5;
  c.exposure_s = 5e-5;
  return c;
}

Mount test_mount() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.20);
  return m;
}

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

FrameObservation frame_with(const std::vector<std::uint32_t>& ids, const Motion& motion, TimeNs t_ns,
                            const LedMap& map) {
  std::vector<DecodedLight> lights;
  for (std::uint32_t id : ids) lights.push_back(observe(*map.find(id), motion, t_ns));
  return assemble_frame(t_ns, std::move(lights), test_camera(), &map);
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
    auto key = localizer_->add_frame_observation(frame_with(ids, motion, t_ns, *map_));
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
  // No yaw yet: a single LED cannot be solved, and there is nothing to carry.
  auto no_yaw = frame({1}, still, 10 * kMs);
  ASSERT_TRUE(no_yaw[0].no_fix());
  EXPECT_EQ(no_yaw[0].no_fix()->reason, NoFixReason::kSyncTimeout);

  sensors(still, 20 * kMs, 100 * kMs);
  // A modulated light at a frequency the map does not have.
  FrameObservation unknown = frame_with({1}, still, 100 * kMs, *map_);
  unknown.lights[0].detection.led_id.reset();
  unknown.lights[0].id_outcome = IdOutcome::kNoMatch;
  ASSERT_TRUE(localizer_->add_frame_observation(unknown));
  auto out = localizer_->take_outputs();
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0].no_fix());
  EXPECT_EQ(out[0].no_fix()->reason, NoFixReason::kUnknownLed);

  localizer_->set_map(nullptr);
  auto no_map = frame({}, still, 110 * kMs);
  ASSERT_TRUE(no_map[0].no_fix());
  EXPECT_EQ(no_map[0].no_fix()->reason, NoFixReason::kNoMap);
}

TEST_F(RobotLocalizerTest, InterpolateWaitsForYawThenExpires) {
  make(SyncPolicy::kInterpolate);
  const Motion still;
  sensors(still, 0, 30 * kMs);
  EXPECT_TRUE(frame({1}, still, 40 * kMs).empty());  // waits for a later sample
  EXPECT_EQ(localizer_->pending(), 1u);
  auto out = localizer_->expire(40 * kMs + 200 * kMs);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(out[0].fix());
  EXPECT_GE(out[0].fix()->sync_gap_ns, 10 * kMs);  // matched with the newest, older sample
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
  ASSERT_TRUE(localizer_->add_frame_observation(frame_with({}, still, 100 * kMs, *map_)));
  auto late = localizer_->add_frame_observation(frame_with({}, still, 50 * kMs, *map_));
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
  const FrameObservation f = assemble_frame(1'000 * kMs, {a, b}, camera, map.get());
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
  const FrameObservation f = assemble_frame(0, {a, b, lamp}, test_camera(), map.get());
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
