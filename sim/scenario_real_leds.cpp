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
  // The halo is an angle: at this camera's focal length it is ~38 px across
  // at 8 DN (~97 px on the phone), so the stripes need periods of at most
  // ~19 rows to show twice across it: 3-5 kHz at the grid's 20 us rows.
  constexpr double kMinHz = 3000.0, kMaxHz = 5000.0;
  auto freqs = planned_frequencies(spec->map.leds.size(), kMinHz, kMaxHz, spec->camera.line_time_s);
  if (!freqs.ok()) return freqs.error();
  for (std::size_t i = 0; i < spec->map.leds.size(); ++i) {
    spec->map.leds[i].diameter_m = kBareLedEmitterDiameterM;
    spec->map.leds[i].frequency_hz = (*freqs)[i];
  }
  spec->led_peak_dn = kBareLedPeakDn;
  spec->led_halo = kBareLedHalo;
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
