#include "calibration/survey_map_file.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "recording/map_file.h"
#include "recording/text_file.h"

namespace vlp::calibration {
namespace {

// Statistics are for people: a tenth of a millimetre, a hundredth of a hertz.
double round_to(double v, double step) { return std::round(v / step) * step; }

}  // namespace

std::string survey_map_json(const SurveyResult& r) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(map_to_json(r.map));
  auto& leds = j["leds"];
  for (std::size_t i = 0; i < r.leds.size() && i < leds.size(); ++i) {
    const SurveyedLed& s = r.leds[i];
    nlohmann::ordered_json stats;
    stats["detections"] = s.detections;
    stats["inliers"] = s.inliers;
    stats["spread_cm"] = round_to(100.0 * s.spread_m, 0.01);
    stats["position_sigma_cm"] = round_to(100.0 * s.position_sigma_m, 0.001);
    stats["frequency_spread_hz"] = round_to(s.frequency_spread_hz, 0.01);
    stats["frequency_sigma_hz"] = round_to(s.frequency_sigma_hz, 0.001);
    stats["z_estimated"] = s.z_estimated;
    if (s.z_estimated) stats["z_spread_cm"] = round_to(100.0 * s.z_spread_m, 0.01);
    stats["diameter_estimated"] = s.diameter_estimated;
    leds[i]["survey"] = std::move(stats);
  }
  const SurveyCounts& n = r.counts;
  nlohmann::ordered_json summary;
  summary["frames"] = n.frames;
  summary["detections"] = n.detections;
  summary["modulated"] = n.modulated;
  summary["placed"] = n.placed;
  summary["used"] = n.used;
  summary["without_pose"] = n.without_pose;
  summary["frequency_outliers"] = n.frequency_outliers;
  summary["cut_off"] = n.cut_off;
  summary["unmodulated"] = n.unmodulated;
  summary["warnings"] = r.warnings;
  j["survey"] = std::move(summary);
  return j.dump(2) + "\n";
}

Status write_survey_map(const std::filesystem::path& path, const SurveyResult& r) {
  if (Status s = validate(r.map); !s) {
    return make_error(s.error().code, path.string() + ": refusing to write an invalid map: " + s.error().message);
  }
  return write_file_atomically(path, survey_map_json(r));
}

}  // namespace vlp::calibration
