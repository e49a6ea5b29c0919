#include "evaluation/imaging_truth.h"

#include <nlohmann/json.hpp>

#include "recording/map_file.h"
#include "recording/recording_json.h"

namespace vlp::evaluation {

Expected<ImagingTruth> imaging_truth(const Recording& recording) {
  if (!recording.map) return make_error(ErrorCode::kNotFound, "the recording has no map.json");
  ImagingTruth truth{recording.meta.camera, recording.meta.mount, *recording.map, false, {}};
  const nlohmann::json& extra = recording.meta.extra;
  if (!extra.is_object() || !extra.contains("simulator")) return truth;
  const nlohmann::json& sim = extra["simulator"];
  if (!sim.is_object() || !sim.contains("rendered")) return truth;
  const nlohmann::json& rendered = sim["rendered"];
  const std::string source = "recording.json simulator.rendered";
  if (!rendered.is_object()) return make_error(ErrorCode::kInvalidArgument, source + ": expected an object");
  // Parsed as the documents they mirror, so every field is checked the same
  // way as in the stated calibration.
  nlohmann::json meta = {{"format", "vlp-recording"},
                         {"version", 1},
                         {"building", recording.meta.building},
                         {"camera", rendered.value("camera", nlohmann::json())},
                         {"mount", rendered.value("mount", nlohmann::json())}};
  auto parsed_meta = parse_recording_json(meta.dump(), source);
  if (!parsed_meta) return parsed_meta.error();
  nlohmann::json map = {{"format", "vlp-map"},
                        {"version", 1},
                        {"building", recording.map->building},
                        {"leds", rendered.value("leds", nlohmann::json())}};
  auto parsed_map = parse_map_json(map.dump(), source);
  if (!parsed_map) return parsed_map.error();
  // Outages as vlp-sim writes them: [[start_s, end_s], ...] per LED.
  const TimeNs start_ns =
      sim.contains("start_ns") && sim["start_ns"].is_number_integer() ? sim["start_ns"].get<TimeNs>() : TimeNs{0};
  for (const nlohmann::json& led : rendered["leds"]) {  // an array: the map parsed
    if (!led.contains("outages_s") || !led["outages_s"].is_array()) continue;
    const auto id = led["id"].get<std::uint32_t>();  // parsed as the map's
    for (const nlohmann::json& off : led["outages_s"]) {
      if (!off.is_array() || off.size() != 2 || !off[0].is_number() || !off[1].is_number())
        return make_error(ErrorCode::kInvalidArgument,
                          source + ": leds (id " + std::to_string(id) + "): outages_s: expected [start_s, end_s] pairs");
      truth.dark_ns[id].emplace_back(start_ns + s_to_ns(off[0].get<double>()), start_ns + s_to_ns(off[1].get<double>()));
    }
  }
  truth.camera = parsed_meta->camera;
  truth.mount = parsed_meta->mount;
  truth.map = std::move(*parsed_map);
  truth.rendered = true;
  return truth;
}

}  // namespace vlp::evaluation
