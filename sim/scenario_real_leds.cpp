// The grid's stops under the two kinds of real LED of sim/led_models.h, so
// that CI covers what the Luxapose photos showed without the photos.

#include <cmath>

#include "sim/led_models.h"
#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {

Expected<ScenarioSpec> make_bloom_scenario(const ScenarioOptions& options) {
  auto spec = make_grid_scenario(options);
  if (!spec.ok()) return spec.error();
  spec->name = "bloom";
  spec->description = "grid stops under bare LEDs: saturated cores in wide halos that carry the stripes";
  // The scenarios' camera (2048 px wide, f 2196 px: 50 degrees) as a phone-
  // class module with the Lumia's 1.12 um pixels, like the small modules
  // robots carry (a 2.3 mm wide sensor behind a 2.5 mm lens): the photos'
  // point-spread wing, 10 px. The same module read out at another width
  // (tests' small frames) has pixels as much larger, its wing as much
  // shorter in pixels, as its focal length is.
  const double pixel_pitch_um = kPhonePixelPitchUm * kScenarioWidthPx / spec->camera.width_px;
  spec->optics.psf_wing = phone_class_psf_wing(pixel_pitch_um);
  // A bare COB of 13 mm at the grid's 2.53 m above the camera images at
  // 5.6 px radius, as the rig's 5 mm LED did on the phone, so its halo holds
  // as much light and spans the photos' ~90 px: 4 to 9 periods of 2-5 kHz at
  // the grid's 20 us rows. (The rig's 5 mm LED here: 2.2 px, a sixth of the
  // light, a ~45 px halo, 2-4 periods; tests/sim/frame_renderer_test.cpp
  // checks how the halo scales.)
  constexpr double kCobDiameterM = 0.013;
  constexpr double kMinHz = 2000.0, kMaxHz = 5000.0;
  auto freqs = planned_frequencies(spec->map.leds.size(), kMinHz, kMaxHz, spec->camera.line_time_s);
  if (!freqs.ok()) return freqs.error();
  for (std::size_t i = 0; i < spec->map.leds.size(); ++i) {
    spec->map.leds[i].diameter_m = kCobDiameterM;
    spec->map.leds[i].frequency_hz = (*freqs)[i];
  }
  // The photos' level, at this camera's exposure (same pixels and aperture
  // class: the light in a pixel goes with the exposure alone).
  spec->led_peak_dn = kBareLedPeakDn * spec->camera.exposure_s / kPhotosExposureS;
  spec->led_halo.reset();
  return spec;
}

Expected<ScenarioSpec> make_bulb_scenario(const ScenarioOptions& options) {
  auto spec = make_grid_scenario(options);
  if (!spec.ok()) return spec.error();
  spec->name = "bulb";
  spec->description = "grid stops under diffused bulbs: unsaturated discs with a soft edge and a faint glow";
  for (Led& led : spec->map.leds) led.diameter_m = kDiffusedBulbDiameterM;
  spec->led_peak_dn = kDiffusedBulbPeakDn;
  spec->led_halo = kDiffusedBulbHalo;
  spec->optics.edge_width_px = std::max(spec->optics.edge_width_px, kDiffusedBulbEdgeRad * spec->camera.fx_px);
  return spec;
}

}  // namespace vlp::sim
