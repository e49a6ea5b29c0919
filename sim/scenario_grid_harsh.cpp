// The grid under harsh imaging (issue 12): 3x the read noise, a 1.8 px
// point-spread function, 4x the exposure time, a gamma-encoded output
// (2.2) and 2 % ambient light. The LED levels stay those of the grid: the
// camera's gain follows the longer exposure down (auto exposure), so what
// gets harder is the picture, not the saturation. With 4x the exposure a
// row integrates 10 rows' worth of time, so the grid's planned 5 kHz LED
// (a period of 10 rows) would show no stripes at all; this building's
// periods (27, 19 and 13 rows, those of issue 12's edge-strip-harsh frame)
// stay clear of the exposure's multiples.

#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kReadNoiseFactor = 3.0;
constexpr double kBlurSigmaPx = 1.8;
constexpr double kExposureFactor = 4.0;
constexpr double kGamma = 2.2;
constexpr double kAmbientFraction = 0.02;
constexpr int kPeriodRows[3] = {27, 19, 13};

}  // namespace

Expected<ScenarioSpec> make_grid_harsh_scenario(const ScenarioOptions& options) {
  auto grid = make_grid_scenario(options);
  if (!grid.ok()) return grid.error();
  ScenarioSpec spec = std::move(*grid);
  spec.name = "grid-harsh";
  spec.description =
      "the grid under harsh imaging: 3x read noise, PSF 1.8 px, 4x exposure, gamma 2.2, 2 % ambient; "
      "LEDs at 27, 19, 13 rows a period";
  spec.optics.read_noise_dn *= kReadNoiseFactor;
  spec.optics.blur_sigma_px = kBlurSigmaPx;
  spec.optics.gamma = kGamma;
  spec.optics.ambient_fraction = kAmbientFraction;
  spec.camera.exposure_s *= kExposureFactor;
  for (std::size_t i = 0; i < spec.map.leds.size() && i < std::size(kPeriodRows); ++i)
    spec.map.leds[i].frequency_hz = 1.0 / (kPeriodRows[i] * spec.camera.line_time_s);
  if (Status s = validate(spec); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
