// Detections of a recording rendered with calibration errors are scored
// against the calibration the images were made with: a disc the stated
// calibration puts fully on the sensor may really be cut by its edge.

#include "evaluation/imaging_truth.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/solver_common.h"
#include "evaluation/recording_score.h"

namespace vlp::evaluation {
namespace {

constexpr TimeNs kMs = 1'000'000;

Recording stated_recording() {
  Recording r;
  r.meta.building = "sim";
  CameraModel& c = r.meta.camera;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = 2e-5;
  c.exposure_s = 5e-5;
  LedMap map;
  map.building = "sim";
  // Seen from the origin 2.5 m below and 1.0 m ahead: centre u = 1023.5 +
  // 878.4 px, disc 131.8 px: its edge 79 px clear of the sensor's right edge.
  map.leds = {Led{1, 2000.0, Eigen::Vector3d(1.0, 0.0, 2.5), 0.15}};
  r.map = map;
  r.frames = {{100 * kMs, "a.png", 0, 0}};
  r.truth = {{0, 0.0, 0.0, 0.0, 0.0}, {1000 * kMs, 0.0, 0.0, 0.0, 0.0}};
  return r;
}

// "simulator"."rendered" as vlp-sim writes it, the principal point moved by
// cx_shift_px along u.
void add_rendered(Recording& r, double cx_shift_px) {
  const CameraModel& c = r.meta.camera;
  const Led& led = r.map->leds[0];
  r.meta.extra["simulator"]["rendered"] = {
      {"camera",
       {{"width", c.width_px}, {"height", c.height_px}, {"fx", c.fx_px}, {"fy", c.fy_px}, {"cx", c.cx_px + cx_shift_px},
        {"cy", c.cy_px}, {"distortion", c.distortion}, {"line_time_s", c.line_time_s}, {"exposure_s", c.exposure_s}}},
      {"mount", {{"translation", {0.0, 0.0, 0.0}}, {"rotation", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}},
      {"leds",
       {{{"id", led.id}, {"frequency_hz", led.frequency_hz}, {"x", led.position_m.x()}, {"y", led.position_m.y()},
         {"z", led.position_m.z()}, {"diameter_m", led.diameter_m}, {"phase_s", 1e-4}}}}};
}

TEST(ImagingTruthTest, StatedCalibrationWithoutARenderedOne) {
  const Recording r = stated_recording();
  const auto t = imaging_truth(r);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_FALSE(t->rendered);
  EXPECT_EQ(t->camera.cx_px, r.meta.camera.cx_px);
  Recording no_map = r;
  no_map.map.reset();
  EXPECT_FALSE(imaging_truth(no_map).ok());
}

TEST(ImagingTruthTest, RenderedCalibrationWhenTheSimulatorKeptIt) {
  Recording r = stated_recording();
  add_rendered(r, 100.0);
  const auto t = imaging_truth(r);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_TRUE(t->rendered);
  EXPECT_EQ(t->camera.cx_px, r.meta.camera.cx_px + 100.0);
  ASSERT_EQ(t->map.leds.size(), 1u);
  EXPECT_EQ(t->map.leds[0].position_m, r.map->leds[0].position_m);
  // A bad field is named, not taken.
  r.meta.extra["simulator"]["rendered"]["camera"]["fx"] = "wide";
  const auto bad = imaging_truth(r);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("fx"), std::string::npos) << bad.error().message;
}

TEST(ImagingTruthTest, FullyInViewFollowsTheRenderedCalibration) {
  Recording r = stated_recording();
  // No detection at all: the question is only whether the disc counts as
  // fully in view (and so as missed).
  RecordingScore stated = score_recording(r, {}, {});
  ASSERT_TRUE(stated.detections);
  EXPECT_EQ(stated.detections->fully_in_view, 1u);
  // Rendered 100 px further right, the disc crosses the sensor's edge by
  // 21 px: not fully in view, so not a miss.
  add_rendered(r, 100.0);
  const RecordingScore rendered = score_recording(r, {}, {});
  ASSERT_TRUE(rendered.detections);
  EXPECT_TRUE(rendered.detections_against_rendered);
  EXPECT_EQ(rendered.detections->fully_in_view, 0u);
  EXPECT_TRUE(rendered.warnings.empty());
  // One that does not parse: scored against the stated one, with a warning.
  r.meta.extra["simulator"]["rendered"]["mount"] = "level";
  const RecordingScore fallback = score_recording(r, {}, {});
  EXPECT_EQ(fallback.detections->fully_in_view, 1u);
  ASSERT_EQ(fallback.warnings.size(), 1u);
  EXPECT_NE(format_recording_score(fallback).find("warning"), std::string::npos);
}

TEST(ImagingTruthTest, AnLedInAnOutageIsNotInView) {
  Recording r = stated_recording();
  r.frames = {{100 * kMs, "a.png", 0, 0}, {600 * kMs, "b.png", 0, 0}};
  add_rendered(r, 0.0);
  r.meta.extra["simulator"]["start_ns"] = 0;
  r.meta.extra["simulator"]["rendered"]["leds"][0]["outages_s"] = {{0.05, 0.5}};
  const RecordingScore s = score_recording(r, {}, {});
  ASSERT_TRUE(s.detections);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.detections->fully_in_view, 1u);  // the frame after the outage only
  r.meta.extra["simulator"]["rendered"]["leds"][0]["outages_s"] = {{0.05}};
  EXPECT_FALSE(imaging_truth(r).ok());
}

}  // namespace
}  // namespace vlp::evaluation
