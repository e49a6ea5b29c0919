// The survey pipeline on synthetic detections: exact observations from the
// core's forward model (predict_observation), so every error is the
// algorithm's, plus injected outliers and bad inputs.
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "calibration/survey_accumulator.h"
#include "core/solver_common.h"

namespace vlp::calibration {
namespace {

constexpr TimeNs kStartNs = 1'000'000'000;
constexpr double kSpeedMps = 0.5;
constexpr double kFrameRateHz = 30.0;
constexpr double kPoseRateHz = 20.0;

CameraModel camera() {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.distortion = {-0.05, 0.01, 0.0, 0.0, 0.0};
  c.line_time_s = 29e-6;
  c.exposure_s = 50e-6;
  return c;
}

Mount mount() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.20);
  return m;
}

Led led(std::uint32_t id, double f, double x, double y, double z) {
  Led l;
  l.id = id;
  l.frequency_hz = f;
  l.position_m = Eigen::Vector3d(x, y, z);
  l.diameter_m = 0.15;
  return l;
}

// 1600 Hz is used twice, 8 m apart.
std::vector<Led> truth_leds() {
  return {led(1, 1600.0, 1.5, 1.5, 2.73), led(2, 2400.0, 3.5, 1.7, 2.75), led(3, 3300.0, 5.5, 1.3, 2.71),
          led(4, 1600.0, 9.5, 1.5, 2.74)};
}

// Straight along y = 1.5 from x = 0, slightly turning, at kSpeedMps.
Pose2 pose_at(double t_s) { return Pose2{kSpeedMps * t_s, 1.5 + 0.02 * std::sin(0.3 * t_s), 0.0, 0.05 * std::sin(0.3 * t_s)}; }

struct Scene {
  std::vector<std::pair<TimeNs, std::vector<Detection>>> frames;
  std::vector<TimedPose> poses;
};

// Every LED whose full disc lies inside the sensor in every frame of a
// drive of duration_s, frequency noise sigma_hz.
Scene make_scene(const std::vector<Led>& leds, double duration_s, double sigma_hz, unsigned seed) {
  const CameraModel cam = camera();
  std::mt19937 rng(seed);
  std::normal_distribution<double> f_noise(0.0, sigma_hz);
  Scene s;
  for (double t = 0.0; t <= duration_s; t += 1.0 / kPoseRateHz) s.poses.push_back({kStartNs + s_to_ns(t), pose_at(t)});
  for (double t = 0.0; t <= duration_s - 0.1; t += 1.0 / kFrameRateHz) {
    const TimeNs frame_ns = kStartNs + s_to_ns(t);
    std::vector<Detection> dets;
    for (const Led& l : leds) {
      // The LED's row fixes its exposure instant, which moves the robot a
      // little: iterate the forward model to a consistent pair.
      std::optional<PredictedObservation> seen = predict_observation(cam, mount(), pose_at(t), l);
      for (int it = 0; it < 3 && seen; ++it) {
        const TimeNs exposure_ns = frame_ns + s_to_ns(cam.row_mid_exposure_s(seen->centre_px.y()));
        seen = predict_observation(cam, mount(), pose_at(ns_to_s(exposure_ns - kStartNs)), l);
      }
      if (!seen) continue;
      const double r = 0.5 * seen->diameter_px + 2.0;
      const Eigen::Vector2d c = seen->centre_px;
      if (c.x() < r || c.y() < r || c.x() > cam.width_px - 1 - r || c.y() > cam.height_px - 1 - r) continue;
      Detection d;
      d.kind = LightKind::kModulated;
      d.u_px = c.x();
      d.v_px = c.y();
      d.diameter_px = seen->diameter_px;
      d.centre_sigma_px = 0.1;
      d.diameter_sigma_px = 0.1;
      d.frequency_hz = l.frequency_hz + f_noise(rng);
      d.frequency_sigma_hz = sigma_hz;
      d.period_rows = 1.0 / (d.frequency_hz * cam.line_time_s);
      d.confidence = 0.9;
      dets.push_back(d);
    }
    s.frames.emplace_back(frame_ns, std::move(dets));
  }
  return s;
}

SurveyAccumulator feed(const Scene& s, bool shuffle = false) {
  auto acc = SurveyAccumulator::create(camera(), mount());
  EXPECT_TRUE(acc.ok());
  auto frames = s.frames;
  if (shuffle) std::shuffle(frames.begin(), frames.end(), std::mt19937(99));
  for (const auto& [t, dets] : frames) EXPECT_TRUE(acc->add_detections(t, dets).ok());
  for (const auto& p : s.poses) EXPECT_TRUE(acc->add_slam_pose(p.t_ns, p.pose).ok());
  return std::move(*acc);
}

SurveyOptions by_diameter() {
  SurveyOptions o;
  o.building = "test";
  o.led_diameter_m = 0.15;
  return o;
}

const SurveyedLed* nearest(const SurveyResult& r, const Led& truth) {
  const SurveyedLed* best = nullptr;
  for (const auto& l : r.leds)
    if (!best || (l.led.position_m - truth.position_m).norm() < (best->led.position_m - truth.position_m).norm())
      best = &l;
  return best;
}

TEST(SurveySolver, ExactObservationsGiveTheLedsBack) {
  const Scene scene = make_scene(truth_leds(), 22.0, 2.0, 1);
  auto r = feed(scene).finish(by_diameter());
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->leds.size(), 4u);  // the reused 1600 Hz gives two LEDs
  for (const Led& t : truth_leds()) {
    const SurveyedLed* s = nearest(*r, t);
    ASSERT_NE(s, nullptr);
    EXPECT_LT((s->led.position_m - t.position_m).head<2>().norm(), 0.002) << t.id;
    EXPECT_NEAR(s->led.position_m.z(), t.position_m.z(), 0.002) << t.id;
    EXPECT_NEAR(s->led.frequency_hz, t.frequency_hz, 1.0) << t.id;
    EXPECT_TRUE(s->z_estimated);
    EXPECT_GT(s->inliers, 50u);
  }
  // Ids by frequency: the two 1600 Hz LEDs are 1 and 2, ordered by x.
  EXPECT_EQ(r->map.leds[0].id, 1u);
  EXPECT_LT(r->map.leds[0].position_m.x(), r->map.leds[1].position_m.x());
  EXPECT_NEAR(r->map.leds[1].frequency_hz, 1600.0, 1.0);
  EXPECT_EQ(r->peaks.size(), 3u);
  EXPECT_EQ(r->map.building, "test");
}

TEST(SurveySolver, GivenCeilingHeightPlacesAtItAndEstimatesDiameters) {
  std::vector<Led> leds = truth_leds();
  for (Led& l : leds) l.position_m.z() = 2.73;
  const Scene scene = make_scene(leds, 22.0, 2.0, 2);
  SurveyOptions o;
  o.building = "test";
  o.ceiling_height_m = 2.73;
  auto r = feed(scene).finish(o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->leds.size(), 4u);
  for (const Led& t : leds) {
    const SurveyedLed* s = nearest(*r, t);
    EXPECT_LT((s->led.position_m - t.position_m).norm(), 0.002) << t.id;
    EXPECT_NEAR(s->led.diameter_m, 0.15, 0.001) << t.id;
    EXPECT_TRUE(s->diameter_estimated);
    EXPECT_FALSE(s->z_estimated);
  }
}

TEST(SurveySolver, OutliersDoNotPullLedsAndGhostsAreNotInvented) {
  Scene scene = make_scene(truth_leds(), 22.0, 2.0, 3);
  std::size_t blurred = 0, ghosts = 0;
  for (auto& [t, dets] : scene.frames) {
    std::vector<Detection> extra;
    for (Detection& d : dets) {
      if (std::abs(d.frequency_hz - 1600.0) < 20.0 && blurred++ % 5 == 0) d.u_px += 60.0;  // smeared centre: ~7 cm
      if (std::abs(d.frequency_hz - 3300.0) < 20.0 && ghosts < 12) {
        Detection g = d;  // the same disc mis-decoded at another LED's frequency
        g.frequency_hz = 2400.0;
        g.u_px += 1.0;
        extra.push_back(g);
        ++ghosts;
      }
    }
    dets.insert(dets.end(), extra.begin(), extra.end());
  }
  auto r = feed(scene).finish(by_diameter());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->leds.size(), 4u);
  for (const Led& t : truth_leds()) {
    const SurveyedLed* s = nearest(*r, t);
    EXPECT_LT((s->led.position_m - t.position_m).head<2>().norm(), 0.003) << t.id;
  }
  EXPECT_FALSE(r->warnings.empty());
  EXPECT_GT(r->counts.detections - r->counts.used, blurred / 5);
}

TEST(SurveySolver, ResultDoesNotDependOnArrivalOrder) {
  const Scene scene = make_scene(truth_leds(), 22.0, 2.0, 4);
  auto a = feed(scene, false).finish(by_diameter());
  auto b = feed(scene, true).finish(by_diameter());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->map.leds.size(), b->map.leds.size());
  for (std::size_t i = 0; i < a->map.leds.size(); ++i) {
    EXPECT_EQ(a->map.leds[i].position_m, b->map.leds[i].position_m);
    EXPECT_EQ(a->map.leds[i].frequency_hz, b->map.leds[i].frequency_hz);
  }
}

TEST(SurveySolver, StatusShowsCoverageAndFrequenciesSoFar) {
  const Scene scene = make_scene(truth_leds(), 22.0, 2.0, 5);
  auto acc = SurveyAccumulator::create(camera(), mount());
  ASSERT_TRUE(acc.ok());
  for (const auto& [t, dets] : scene.frames) ASSERT_TRUE(acc->add_detections(t, dets).ok());
  SurveyStatus before = acc->status();
  EXPECT_EQ(before.frames, scene.frames.size());
  EXPECT_EQ(before.modulated_with_pose, 0u);
  EXPECT_EQ(before.frequencies_hz.size(), 3u);
  for (const auto& p : scene.poses) ASSERT_TRUE(acc->add_slam_pose(p.t_ns, p.pose).ok());
  SurveyStatus after = acc->status();
  EXPECT_EQ(after.modulated_with_pose, after.modulated);
  EXPECT_EQ(after.poses, scene.poses.size());
}

TEST(SurveySolver, BadInputGetsAClearMessage) {
  const Scene scene = make_scene(truth_leds(), 22.0, 2.0, 6);
  // No SLAM poses.
  {
    auto acc = SurveyAccumulator::create(camera(), mount());
    for (const auto& [t, dets] : scene.frames) ASSERT_TRUE(acc->add_detections(t, dets).ok());
    auto r = acc->finish(by_diameter());
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
    EXPECT_NE(r.error().message.find("SLAM"), std::string::npos);
  }
  // Poses that cover none of the frames (another clock).
  {
    auto acc = SurveyAccumulator::create(camera(), mount());
    for (const auto& [t, dets] : scene.frames) ASSERT_TRUE(acc->add_detections(t, dets).ok());
    for (const auto& p : scene.poses) ASSERT_TRUE(acc->add_slam_pose(p.t_ns + 3'600'000'000'000, p.pose).ok());
    auto r = acc->finish(by_diameter());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cover none"), std::string::npos) << r.error().message;
  }
  // Out-of-order poses are refused as they come.
  {
    auto acc = SurveyAccumulator::create(camera(), mount());
    ASSERT_TRUE(acc->add_slam_pose(2000, Pose2{}).ok());
    Status s = acc->add_slam_pose(1000, Pose2{});
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kOutOfOrder);
  }
  // Zero detections.
  {
    auto acc = SurveyAccumulator::create(camera(), mount());
    for (const auto& [t, dets] : scene.frames) ASSERT_TRUE(acc->add_detections(t, {}).ok());
    for (const auto& p : scene.poses) ASSERT_TRUE(acc->add_slam_pose(p.t_ns, p.pose).ok());
    auto r = acc->finish(by_diameter());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("no light was detected"), std::string::npos) << r.error().message;
  }
  // Lights only ever seen cut off by the image edge.
  {
    auto acc = SurveyAccumulator::create(camera(), mount());
    for (const auto& [t, dets] : scene.frames) {
      std::vector<Detection> cut = dets;
      for (Detection& d : cut) d.kind = LightKind::kCutOff, d.frequency_hz = 0.0;
      ASSERT_TRUE(acc->add_detections(t, cut).ok());
    }
    for (const auto& p : scene.poses) ASSERT_TRUE(acc->add_slam_pose(p.t_ns, p.pose).ok());
    auto r = acc->finish(by_diameter());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("seen as a full disc"), std::string::npos) << r.error().message;
  }
  // Both or neither of ceiling height and LED diameter.
  {
    SurveyOptions o = by_diameter();
    o.ceiling_height_m = 2.7;
    auto r = feed(scene).finish(o);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  }
}

TEST(SurveySolver, LedCountNamesTheLightNeverSeenWhole) {
  Scene scene = make_scene(truth_leds(), 22.0, 2.0, 7);
  // A fifth light beside the path, seen only as cut-off discs near the
  // image edge: placed by its centre at the ceiling height.
  const CameraModel cam = camera();
  for (auto& [t, dets] : scene.frames) {
    const Pose2 p = pose_at(ns_to_s(t - kStartNs));
    if (std::abs(p.x_m - 7.5) > 0.6) continue;
    auto seen = predict_observation(cam, mount(), p, led(9, 4000.0, 7.5, 2.3, 2.73));
    ASSERT_TRUE(seen.has_value());
    Detection d;
    d.kind = LightKind::kCutOff;
    d.u_px = seen->centre_px.x();
    d.v_px = seen->centre_px.y();
    d.diameter_px = seen->diameter_px;
    dets.push_back(d);
  }
  SurveyOptions o = by_diameter();
  o.led_count = 5;
  auto r = feed(scene).finish(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("found 4 of the 5"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("(7.5"), std::string::npos) << r.error().message;
  // Without the count the map is made, with a warning about that light.
  auto ok = feed(scene).finish(by_diameter());
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  ASSERT_EQ(ok->unseen_lights.size(), 1u);
  EXPECT_NEAR(ok->unseen_lights[0].position_m.x(), 7.5, 0.05);
  // With a count below what is found, the least supported go.
  o.led_count = 3;
  auto cut = feed(scene).finish(o);
  ASSERT_TRUE(cut.ok()) << cut.error().message;
  EXPECT_EQ(cut->leds.size(), 3u);
}

}  // namespace
}  // namespace vlp::calibration
