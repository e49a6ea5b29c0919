#include "sim/simulation.h"

#include <nlohmann/json.hpp>

#include "recording/map_file.h"
#include "sim/random.h"

namespace vlp::sim {
namespace {

nlohmann::json camera_json(const CameraModel& c) {
  return {{"width", c.width_px}, {"height", c.height_px}, {"fx", c.fx_px},          {"fy", c.fy_px},
          {"cx", c.cx_px},       {"cy", c.cy_px},         {"distortion", c.distortion}, {"line_time_s", c.line_time_s},
          {"exposure_s", c.exposure_s}};
}

nlohmann::json mount_json(const Mount& m) {
  nlohmann::json rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({m.rotation(r, 0), m.rotation(r, 1), m.rotation(r, 2)});
  return {{"translation", {m.translation_m.x(), m.translation_m.y(), m.translation_m.z()}}, {"rotation", rotation}};
}

}  // namespace

Expected<Simulation> Simulation::create(const ScenarioSpec& spec, const SimulationOptions& options) {
  if (Status s = validate(spec); !s.ok()) return s.error();
  Simulation sim;
  sim.spec_ = std::make_shared<const ScenarioSpec>(spec);
  sim.options_ = options;
  sim.written_ = Calibration{spec.camera, spec.mount, spec.map};
  sim.rendered_ = sim.written_;
  if (options.calibration_error) {
    RandomStream rng(options.calibration_seed.value_or(options.seed), RandomStreamId::kCalibrationError);
    sim.rendered_ = perturb_calibration(sim.written_, options.calibration_error_params, rng);
  }

  RenderScene scene;
  scene.camera = sim.rendered_.camera;
  scene.mount = sim.rendered_.mount;
  scene.optics = spec.optics;
  scene.trajectory = spec.trajectory;
  // Each LED blinks with a phase uniform over its period, fixed for the run
  // (drivers are not synchronised with each other or with the camera).
  RandomStream phases(options.seed, RandomStreamId::kLedPhases);
  for (const Led& led : sim.rendered_.map.leds) {
    LightSource light;
    light.shape = LightShape::kDisc;
    light.centre_m = led.position_m;
    light.diameter_m = led.diameter_m;
    light.peak_dn = spec.led_peak_dn;
    light.halo = spec.led_halo;
    const double phase_s = phases.uniform(0.0, 1.0 / led.frequency_hz);
    sim.led_phases_s_.push_back(phase_s);
    light.modulation = SquareWave{led.frequency_hz, phase_s};
    if (auto it = spec.led_outages.find(led.id); it != spec.led_outages.end()) light.off = it->second;
    light.led_id = led.id;
    scene.lights.push_back(std::move(light));
  }
  scene.lights.insert(scene.lights.end(), spec.interference.begin(), spec.interference.end());
  auto renderer = SceneRenderer::create(std::move(scene), options.seed);
  if (!renderer.ok()) return renderer.error();
  sim.renderer_ = std::move(*renderer);

  for (double t_s : spec.frame_times_s) sim.frame_times_ns_.push_back(spec.start_ns + s_to_ns(t_s));
  return sim;
}

void Simulation::render_frame(std::size_t k, RenderScratch& scratch, RenderedFrame& out) const {
  // From the integer time stamp, so images and frames.csv agree exactly.
  const double t_s = ns_to_s(frame_times_ns_[k] - spec_->start_ns);
  renderer_->render(t_s, mix_seed(options_.seed, static_cast<std::uint64_t>(RandomStreamId::kFrameBase) + k),
                    scratch, out);
}

RecordingMeta Simulation::recording_meta() const {
  RecordingMeta meta;
  meta.building = spec_->building;
  meta.camera = written_.camera;
  meta.mount = written_.mount;
  const auto& o = spec_->optics;
  const auto& s = spec_->sensors;
  nlohmann::json leds = nlohmann::json::array();
  for (std::size_t i = 0; i < rendered_.map.leds.size(); ++i) {
    const Led& led = rendered_.map.leds[i];
    nlohmann::json outages = nlohmann::json::array();
    if (auto it = spec_->led_outages.find(led.id); it != spec_->led_outages.end())
      for (const auto& off : it->second) outages.push_back({off.start_s, off.end_s});
    leds.push_back({{"id", led.id},
                    {"frequency_hz", led.frequency_hz},
                    {"x", led.position_m.x()},
                    {"y", led.position_m.y()},
                    {"z", led.position_m.z()},
                    {"diameter_m", led.diameter_m},
                    {"phase_s", led_phases_s_[i]},
                    {"outages_s", outages}});
  }
  nlohmann::json sim = {
      {"generator", "vlp-sim"},
      {"scenario", spec_->name},
      {"description", spec_->description},
      {"seed", options_.seed},
      {"frames", frame_times_ns_.size()},
      {"start_ns", spec_->start_ns},
      {"led_peak_dn", spec_->led_peak_dn},
      {"interference_lights", spec_->interference.size()},
      {"optics",
       {{"blur_sigma_px", o.blur_sigma_px},
        {"edge_width_px", o.edge_width_px},
        {"vignetting_strength", o.vignetting_strength},
        {"background_dn", o.background_dn},
        {"gain_dn_per_electron", o.gain_dn_per_electron},
        {"read_noise_dn", o.read_noise_dn},
        {"ambient_fraction", o.ambient_fraction},
        {"gamma", o.gamma}}},
      {"sensors",
       {{"yaw_rate_hz", s.yaw_rate_hz},
        {"yaw_noise_sigma_rad", s.yaw_noise_sigma_rad},
        {"yaw_bias_initial_rad", s.yaw_bias_initial_rad},
        {"yaw_bias_walk_rad_per_sqrt_s", s.yaw_bias_walk_rad_per_sqrt_s},
        {"odom_rate_hz", s.odom_rate_hz},
        {"odom_frame", "base_link at the first odom sample (identity at t0)"},
        {"odom_speed_scale_error", s.odom_speed_scale_error},
        {"odom_yaw_rate_scale_error", s.odom_yaw_rate_scale_error},
        {"odom_yaw_rate_bias_radps", s.odom_yaw_rate_bias_radps},
        {"slam", spec_->write_slam},
        {"slam_position_sigma_m", s.slam_position_sigma_m},
        {"slam_yaw_sigma_rad", s.slam_yaw_sigma_rad}}},
      {"calibration_error", options_.calibration_error},
      {"rendered", {{"camera", camera_json(rendered_.camera)}, {"mount", mount_json(rendered_.mount)}, {"leds", leds}}},
  };
  if (options_.calibration_error) {
    const auto& p = options_.calibration_error_params;
    sim["calibration_error_sigma"] = {{"led_position_m", p.led_position_sigma_m},
                                      {"focal_length_rel", p.focal_length_rel_sigma},
                                      {"principal_point_px", p.principal_point_sigma_px},
                                      {"mount_rotation_rad", p.mount_rotation_sigma_rad},
                                      {"mount_translation_m", p.mount_translation_sigma_m}};
    sim["calibration_seed"] = options_.calibration_seed.value_or(options_.seed);
  }
  meta.extra["simulator"] = std::move(sim);
  return meta;
}

}  // namespace vlp::sim
