#include "sim/scenario.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/simulation.h"

namespace vlp::sim {
namespace {

ScenarioOptions tiny(int frames) {
  ScenarioOptions o;
  o.size = frames;
  o.width_px = 256;
  o.height_px = 192;
  return o;
}

TEST(Scenarios, EveryNamedScenarioBuildsSmall) {
  for (const auto& name : scenario_names()) {
    auto spec = make_scenario(name, tiny(10));
    ASSERT_TRUE(spec.ok()) << name << ": " << spec.error().message;
    EXPECT_EQ(spec->frame_times_s.size(), 10u) << name;
    EXPECT_EQ(spec->name, name);
    EXPECT_TRUE(validate(*spec).ok());
  }
  EXPECT_FALSE(make_scenario("nope", tiny(1)).ok());
}

TEST(Scenarios, FullSizeGridIsThePapersExperiment) {
  auto spec = make_grid_scenario(ScenarioOptions{});
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  EXPECT_EQ(spec->frame_times_s.size(), 325u);  // 65 stops x 5 frames
  EXPECT_EQ(spec->map.leds.size(), 3u);
  for (const auto& led : spec->map.leds) EXPECT_DOUBLE_EQ(led.position_m.z(), 2.73);
  EXPECT_EQ(spec->camera.width_px, 2048);
  EXPECT_NEAR(spec->sensors.yaw_noise_sigma_rad, 0.3 * 3.14159265 / 180.0, 1e-9);
}

TEST(Scenarios, GridHasAnLedFullyInViewInEveryFrame) {
  auto spec = make_grid_scenario(tiny(60));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto sim = Simulation::create(*spec, SimulationOptions{});
  ASSERT_TRUE(sim.ok()) << sim.error().message;
  RenderScratch scratch;
  RenderedFrame frame;
  for (std::size_t k = 0; k < sim->frame_count(); ++k) {
    sim->render_frame(k, scratch, frame);
    bool led_in_view = false;
    for (const auto& l : frame.lights)
      led_in_view |= l.fully_in_view && sim->renderer().scene().lights[l.light_index].led_id.has_value();
    EXPECT_TRUE(led_in_view) << "frame " << k;
  }
}

TEST(Scenarios, FastIdUsesTheCalibrationPapersTable) {
  auto spec = make_fast_id_scenario(tiny(5));
  ASSERT_TRUE(spec.ok());
  EXPECT_DOUBLE_EQ(spec->camera.line_time_s, 29e-6);
  ASSERT_EQ(spec->map.leds.size(), 4u);
  EXPECT_DOUBLE_EQ(spec->map.leds[3].frequency_hz, 4919.8);
}

TEST(Scenarios, MovingStaysWithinSpeedAndTurnLimits) {
  auto spec = make_moving_scenario(ScenarioOptions{});
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  double max_v = 0.0, max_w = 0.0;
  for (double t = 0.0; t < spec->trajectory.duration_s(); t += 0.01) {
    const Twist tw = spec->trajectory.twist_at(t);
    max_v = std::max(max_v, std::abs(tw.v_mps));
    max_w = std::max(max_w, std::abs(tw.w_radps));
  }
  EXPECT_LE(max_v, 0.8 + 1e-6);
  EXPECT_LE(max_w, 1.0 + 0.01);
  EXPECT_GT(max_w, 0.9);
  EXPECT_FALSE(spec->led_outages.empty());
}

// Issue 12's held-out drive as asked: 1280x1024 at 25 us, at most 0.5 m/s,
// LEDs over 1.5-5 kHz with 1665 Hz and 2000 Hz among them.
TEST(Scenarios, MovingLowfreqIsTheHeldOutDrive) {
  auto spec = make_moving_lowfreq_scenario(ScenarioOptions{});
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  EXPECT_EQ(spec->camera.width_px, 1280);
  EXPECT_EQ(spec->camera.height_px, 1024);
  EXPECT_DOUBLE_EQ(spec->camera.line_time_s, 25e-6);
  bool has_1665 = false, has_2000 = false;
  for (const auto& led : spec->map.leds) {
    EXPECT_GE(led.frequency_hz, 1500.0);
    EXPECT_LE(led.frequency_hz, 5000.0);
    has_1665 |= led.frequency_hz == 1665.0;
    has_2000 |= led.frequency_hz == 2000.0;
  }
  EXPECT_TRUE(has_1665 && has_2000);
  double max_v = 0.0;
  for (double t = 0.0; t < spec->trajectory.duration_s(); t += 0.01)
    max_v = std::max(max_v, std::abs(spec->trajectory.twist_at(t).v_mps));
  EXPECT_NEAR(max_v, 0.5, 1e-6);
}

TEST(Scenarios, GridHarshIsTheGridUnderHarshImaging) {
  auto grid = make_grid_scenario(tiny(10));
  auto harsh = make_grid_harsh_scenario(tiny(10));
  ASSERT_TRUE(grid.ok() && harsh.ok());
  EXPECT_DOUBLE_EQ(harsh->optics.read_noise_dn, 3.0 * grid->optics.read_noise_dn);
  EXPECT_DOUBLE_EQ(harsh->optics.blur_sigma_px, 1.8);
  EXPECT_DOUBLE_EQ(harsh->camera.exposure_s, 4.0 * grid->camera.exposure_s);
  EXPECT_DOUBLE_EQ(harsh->optics.gamma, 2.2);
  EXPECT_DOUBLE_EQ(harsh->optics.ambient_fraction, 0.02);
  EXPECT_EQ(harsh->frame_times_s, grid->frame_times_s);
  // No LED's period is a multiple of the exposure (it would show no stripes).
  for (const auto& led : harsh->map.leds) {
    const double periods_per_exposure = harsh->camera.exposure_s * led.frequency_hz;
    EXPECT_GT(std::abs(periods_per_exposure - std::round(periods_per_exposure)), 0.2) << led.frequency_hz;
  }
}

TEST(Scenarios, SizeIsValidated) {
  auto spec = make_grid_scenario(tiny(1000));
  ASSERT_FALSE(spec.ok());
  EXPECT_NE(spec.error().message.find("1000"), std::string::npos);
  ScenarioOptions o = tiny(5);
  o.width_px = 10;
  EXPECT_FALSE(make_moving_scenario(o).ok());
}

TEST(Simulation, CalibrationErrorPerturbsTheRenderNotTheWrittenFiles) {
  auto spec = make_grid_scenario(tiny(5));
  ASSERT_TRUE(spec.ok());
  SimulationOptions exact, perturbed;
  perturbed.calibration_error = true;
  auto a = Simulation::create(*spec, exact);
  auto b = Simulation::create(*spec, perturbed);
  ASSERT_TRUE(a.ok() && b.ok());
  // Written: identical to the scenario's nominal values.
  const RecordingMeta ma = a->recording_meta(), mb = b->recording_meta();
  EXPECT_EQ(mb.camera.fx_px, spec->camera.fx_px);
  EXPECT_EQ(mb.camera.cx_px, ma.camera.cx_px);
  EXPECT_EQ(mb.mount.translation_m, ma.mount.translation_m);
  ASSERT_EQ(b->written().map.leds.size(), spec->map.leds.size());
  EXPECT_EQ(b->written().map.leds[0].position_m, spec->map.leds[0].position_m);
  // Rendered: different by about the stated sigmas.
  EXPECT_NE(b->rendered().camera.fx_px, spec->camera.fx_px);
  EXPECT_LT(std::abs(b->rendered().camera.fx_px / spec->camera.fx_px - 1.0), 0.02);
  EXPECT_GT((b->rendered().map.leds[0].position_m - spec->map.leds[0].position_m).norm(), 0.0);
  EXPECT_LT((b->rendered().map.leds[0].position_m - spec->map.leds[0].position_m).norm(), 0.08);
  EXPECT_TRUE(mb.extra["simulator"]["calibration_error"].get<bool>());
  // And the images differ.
  RenderScratch scratch;
  RenderedFrame fa, fb;
  a->render_frame(0, scratch, fa);
  b->render_frame(0, scratch, fb);
  EXPECT_NE(fa.image.pixels, fb.image.pixels);
}

}  // namespace
}  // namespace vlp::sim
