#pragma once
// What hangs on the ceiling, as the renderer sees it: the system's LEDs
// (downward discs, on-off keyed) and ordinary lights (discs or rectangular
// strip lights, always on) that the decoder must learn to ignore.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/expected.h"
#include "sim/on_fraction.h"

namespace vlp::sim {

enum class LightShape { kDisc, kRectangle };

// A time interval during which a light is switched off (an LED outage).
struct OffInterval {
  double start_s = 0.0;
  double end_s = 0.0;
};

// A light's own glow beyond its outline, falling off exponentially with the
// angle from it: the faint glow of a diffused bulb's envelope. Angles, not
// pixels, since it belongs to the light (sim/led_models.h). A bare LED's
// bloom is the camera's instead: OpticsParams::psf_wing (frame_renderer.h).
struct Halo {
  double fraction = 1.0;      // of the light's own level at its outline
  double length_rad = 1e-3;   // 1/e fall-off, as an angle from the outline
};

struct LightSource {
  LightShape shape = LightShape::kDisc;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // map frame; faces straight down
  double diameter_m = 0.0;  // kDisc
  double length_m = 0.0;    // kRectangle: along yaw_rad
  double width_m = 0.0;     // kRectangle: across
  double yaw_rad = 0.0;     // kRectangle
  // Digital numbers a fully lit pixel at the image centre would read before
  // vignetting and noise. Above 255 saturates.
  double peak_dn = 200.0;
  std::optional<SquareWave> modulation;  // nullopt: constant (not an LED of the system)
  std::vector<OffInterval> off;          // sorted, non-overlapping
  std::optional<std::uint32_t> led_id;   // for LEDs of the map
  std::optional<Halo> halo;              // kDisc only; nullopt: a sharp outline
};

inline constexpr double kMaxHaloFraction = 10.0;
inline constexpr double kMaxHaloLengthRad = 0.05;

// How many pixels beyond the outline a light's halo still reaches half a DN,
// for a camera of focal length fx_px (0 without a halo).
double halo_reach_px(const LightSource& light, double fx_px);

inline constexpr std::size_t kMaxLightSources = 10000;
inline constexpr double kMaxLightSizeM = 20.0;

// Finite geometry within limits, positive sizes, sorted off intervals.
Status validate(const LightSource& light);

// Fraction of [start_s, start_s + window_s] during which the light shone:
// the modulation's exact on-fraction with the off intervals taken out.
double light_on_fraction(const LightSource& light, double start_s, double window_s);

// Half the light's extent across its widest direction (for bounding boxes).
double light_radius_m(const LightSource& light);

}  // namespace vlp::sim
