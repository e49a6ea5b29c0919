#include "sim/scenario.h"

#include <cmath>
#include <string>

namespace vlp::sim {

Status validate(const ScenarioSpec& spec) {
  if (Status s = validate(spec.camera); !s.ok()) return s;
  if (Status s = validate(spec.mount); !s.ok()) return s;
  if (Status s = validate(spec.optics); !s.ok()) return s;
  if (Status s = validate(spec.sensors); !s.ok()) return s;
  if (Status s = validate(spec.map); !s.ok()) return s;
  if (spec.frame_times_s.empty())
    return make_error(ErrorCode::kInvalidArgument, "scenario '" + spec.name + "' has no frames");
  if (spec.frame_times_s.size() > kMaxScenarioFrames)
    return make_error(ErrorCode::kLimitExceeded, "scenario '" + spec.name + "' has " +
                                                     std::to_string(spec.frame_times_s.size()) + " frames, more than " +
                                                     std::to_string(kMaxScenarioFrames));
  // The last row of the last frame must still be on the trajectory.
  const double readout_s = spec.camera.row_mid_exposure_s(spec.camera.height_px);
  for (std::size_t i = 0; i < spec.frame_times_s.size(); ++i) {
    const double t = spec.frame_times_s[i];
    if (!std::isfinite(t) || t < 0.0 || t + readout_s > spec.trajectory.duration_s() ||
        (i > 0 && t <= spec.frame_times_s[i - 1]))
      return make_error(ErrorCode::kInvalidArgument,
                        "scenario '" + spec.name + "': frame " + std::to_string(i) + " at " + std::to_string(t) +
                            " s is not increasing or not inside the trajectory (0.." +
                            std::to_string(spec.trajectory.duration_s()) + " s)");
  }
  if (spec.led_halo) {
    LightSource probe;
    probe.diameter_m = 1.0;
    probe.halo = spec.led_halo;
    if (Status s = validate(probe); !s.ok()) return make_error(s.error().code, "led_halo: " + s.error().message);
  }
  if (!(std::isfinite(spec.led_peak_dn) && spec.led_peak_dn > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "led_peak_dn " + std::to_string(spec.led_peak_dn) + " is not positive");
  for (const auto& [id, outages] : spec.led_outages) {
    if (spec.map.find(id) == nullptr)
      return make_error(ErrorCode::kNotFound, "outage for LED " + std::to_string(id) + ", which is not in the map");
  }
  for (std::size_t i = 0; i < spec.interference.size(); ++i) {
    if (Status s = validate(spec.interference[i]); !s.ok())
      return make_error(s.error().code, "interference light " + std::to_string(i) + ": " + s.error().message);
  }
  return Status::Ok();
}

std::vector<std::string> scenario_names() {
  return {"grid", "moving", "interference", "fast-id", "survey", "bloom", "bulb", "moving-lowfreq", "grid-harsh"};
}

Expected<ScenarioSpec> make_scenario(std::string_view name, const ScenarioOptions& options) {
  if (name == "grid") return make_grid_scenario(options);
  if (name == "moving") return make_moving_scenario(options);
  if (name == "interference") return make_interference_scenario(options);
  if (name == "fast-id") return make_fast_id_scenario(options);
  if (name == "survey") return make_survey_scenario(options);
  if (name == "bloom") return make_bloom_scenario(options);
  if (name == "bulb") return make_bulb_scenario(options);
  if (name == "moving-lowfreq") return make_moving_lowfreq_scenario(options);
  if (name == "grid-harsh") return make_grid_harsh_scenario(options);
  std::string known;
  for (const auto& n : scenario_names()) known += (known.empty() ? "" : ", ") + n;
  return make_error(ErrorCode::kNotFound, "unknown scenario '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace vlp::sim
