#include "sim/light_source.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace vlp::sim {

Status validate(const LightSource& light) {
  auto bad = [](const std::string& what) { return make_error(ErrorCode::kInvalidArgument, "light source: " + what); };
  if (!light.centre_m.allFinite()) return bad("centre is not finite");
  if (!std::isfinite(light.peak_dn) || light.peak_dn < 0.0)
    return bad("peak_dn " + std::to_string(light.peak_dn) + " is negative or not finite");
  if (light.shape == LightShape::kDisc) {
    if (!(light.diameter_m > 0.0 && light.diameter_m <= kMaxLightSizeM))
      return bad("disc diameter " + std::to_string(light.diameter_m) + " m outside (0, " +
                 std::to_string(kMaxLightSizeM) + "]");
  } else {
    if (!(light.length_m > 0.0 && light.length_m <= kMaxLightSizeM) ||
        !(light.width_m > 0.0 && light.width_m <= kMaxLightSizeM))
      return bad("rectangle " + std::to_string(light.length_m) + " x " + std::to_string(light.width_m) +
                 " m outside (0, " + std::to_string(kMaxLightSizeM) + "]");
    if (!std::isfinite(light.yaw_rad)) return bad("rectangle yaw is not finite");
  }
  if (light.halo) {
    if (light.shape != LightShape::kDisc) return bad("a halo needs a disc");
    if (!(light.halo->fraction > 0.0 && light.halo->fraction <= kMaxHaloFraction))
      return bad("halo fraction " + std::to_string(light.halo->fraction) + " outside (0, " +
                 std::to_string(kMaxHaloFraction) + "]");
    if (!(light.halo->length_rad > 0.0 && light.halo->length_rad <= kMaxHaloLengthRad))
      return bad("halo length " + std::to_string(light.halo->length_rad) + " rad outside (0, " +
                 std::to_string(kMaxHaloLengthRad) + "]");
  }
  if (light.modulation) {
    if (!(light.modulation->frequency_hz > 0.0) || !std::isfinite(light.modulation->frequency_hz))
      return bad("modulation frequency " + std::to_string(light.modulation->frequency_hz) + " Hz is not positive");
    if (!std::isfinite(light.modulation->phase_s)) return bad("modulation phase is not finite");
  }
  double previous_end_s = -std::numeric_limits<double>::infinity();
  for (const auto& off : light.off) {
    if (!(off.end_s > off.start_s) || off.start_s < previous_end_s)
      return bad("off interval [" + std::to_string(off.start_s) + ", " + std::to_string(off.end_s) +
                 "] s is empty, unsorted or overlaps the previous one");
    previous_end_s = off.end_s;
  }
  return Status::Ok();
}

double light_on_fraction(const LightSource& light, double start_s, double window_s) {
  if (!(window_s > 0.0)) {
    for (const auto& off : light.off)
      if (start_s >= off.start_s && start_s < off.end_s) return 0.0;
    return light.modulation ? on_fraction(*light.modulation, start_s, 0.0) : 1.0;
  }
  const double end_s = start_s + window_s;
  auto lit_s = [&](double a, double b) {
    return light.modulation ? on_time_s(*light.modulation, a, b) : std::max(0.0, b - a);
  };
  double on_s = lit_s(start_s, end_s);
  for (const auto& off : light.off) {
    if (off.end_s <= start_s) continue;
    if (off.start_s >= end_s) break;
    on_s -= lit_s(std::max(off.start_s, start_s), std::min(off.end_s, end_s));
  }
  return std::clamp(on_s / window_s, 0.0, 1.0);
}

double light_radius_m(const LightSource& light) {
  return light.shape == LightShape::kDisc ? 0.5 * light.diameter_m
                                          : 0.5 * std::hypot(light.length_m, light.width_m);
}

}  // namespace vlp::sim

namespace vlp::sim {

double halo_reach_px(const LightSource& light, double fx_px) {
  if (!light.halo) return 0.0;
  constexpr double kNegligibleDn = 0.5;
  const double start_dn = light.halo->fraction * light.peak_dn;
  if (!(start_dn > kNegligibleDn)) return 0.0;
  return light.halo->length_rad * fx_px * std::log(start_dn / kNegligibleDn);
}

}  // namespace vlp::sim
