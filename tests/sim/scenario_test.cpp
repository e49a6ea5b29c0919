#include "sim/scenario.h"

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
