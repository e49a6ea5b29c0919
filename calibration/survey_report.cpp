#include "calibration/survey_report.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace vlp::calibration {
namespace {

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

}  // namespace

void print_survey_report(std::ostream& out, const SurveyResult& r) {
  const SurveyCounts& n = r.counts;
  out << "survey: " << n.frames << " frames, " << n.detections << " lights seen (" << n.modulated << " modulated, "
      << n.cut_off << " cut off or too small, " << n.unmodulated << " unmodulated)\n";
  out << "        " << n.placed << " placed, " << n.used << " used; " << n.without_pose << " without a SLAM pose, "
      << n.frequency_outliers << " off every frequency peak, " << n.unclustered << " in no LED's group\n";
  out << r.leds.size() << " LEDs found, " << r.peaks.size() << " distinct frequencies\n\n";

  out << pad("ID", 4) << pad("FREQUENCY Hz", 14) << pad("+-Hz", 8) << pad("X m", 9) << pad("Y m", 9) << pad("Z m", 8)
      << pad("DIAM m", 8) << pad("USED", 7) << pad("OF", 6) << pad("SPREAD cm", 11) << pad("+-cm", 7)
      << pad("F-SPREAD Hz", 13) << "\n";
  for (const SurveyedLed& s : r.leds) {
    const Led& l = s.led;
    out << pad(std::to_string(l.id), 4) << pad(fmt(l.frequency_hz, 2), 14) << pad(fmt(s.frequency_sigma_hz, 2), 8)
        << pad(fmt(l.position_m.x(), 3), 9) << pad(fmt(l.position_m.y(), 3), 9)
        << pad(fmt(l.position_m.z(), 3) + (s.z_estimated ? "" : "*"), 8)
        << pad(fmt(l.diameter_m, 3) + (s.diameter_estimated ? "" : "*"), 8) << pad(std::to_string(s.inliers), 7)
        << pad(std::to_string(s.detections), 6) << pad(fmt(100.0 * s.spread_m, 2), 11)
        << pad(fmt(100.0 * s.position_sigma_m, 2), 7) << pad(fmt(s.frequency_spread_hz, 2), 13) << "\n";
  }
  out << "(* as given, not estimated; +-: standard error of the merged value)\n";

  if (r.leds.size() >= 2) {
    out << "\ninter-LED distances (horizontal, m):\n" << pad("", 6);
    for (const SurveyedLed& s : r.leds) out << pad(std::to_string(s.led.id), 7);
    out << "\n";
    for (const SurveyedLed& a : r.leds) {
      out << pad(std::to_string(a.led.id), 6);
      for (const SurveyedLed& b : r.leds) {
        const double d = (a.led.position_m - b.led.position_m).head<2>().norm();
        out << pad(a.led.id == b.led.id ? "-" : fmt(d, 3), 7);
      }
      out << "\n";
    }
  }
  if (!r.warnings.empty()) {
    out << "\nwarnings:\n";
    for (const auto& w : r.warnings) out << "  - " << w << "\n";
  }
}

void print_comparison_report(std::ostream& out, const MapComparison& c) {
  out << "comparison with the reference: " << c.matches.size() << " LEDs matched, "
      << c.unmatched_survey_ids.size() << " surveyed LEDs match none (invented?), " << c.unmatched_reference_ids.size()
      << " reference LEDs not found\n";
  if (c.aligned) {
    const double yaw = std::atan2(c.survey_to_reference.rotation(1, 0), c.survey_to_reference.rotation(0, 0));
    out << "alignment survey -> reference: rotation " << fmt(yaw * 180.0 / 3.14159265358979323846, 3)
        << " deg, translation (" << fmt(c.survey_to_reference.translation_m.x(), 3) << ", "
        << fmt(c.survey_to_reference.translation_m.y(), 3) << ", " << fmt(c.survey_to_reference.translation_m.z(), 3)
        << ") m\n";
  } else {
    out << "too few matches to align the frames: errors are in the frames as given\n";
  }
  out << "\n" << pad("REF", 4) << pad("SURVEY", 7) << pad("FREQUENCY Hz", 14) << pad("ERR Hz", 9) << pad("ERR XY cm", 11)
      << pad("ERR Z cm", 10) << "\n";
  for (const LedMatch& m : c.matches) {
    out << pad(std::to_string(m.reference_id), 4) << pad(std::to_string(m.survey_id), 7)
        << pad(fmt(m.survey_frequency_hz, 2), 14) << pad(fmt(m.frequency_error_hz, 2), 9)
        << pad(fmt(100.0 * m.horizontal_error_m, 2), 11) << pad(fmt(100.0 * m.vertical_error_m, 2), 10) << "\n";
  }
  for (auto id : c.unmatched_reference_ids) out << pad(std::to_string(id), 4) << pad("-", 7) << "  not found\n";
  for (auto id : c.unmatched_survey_ids) out << pad("-", 4) << pad(std::to_string(id), 7) << "  in no reference\n";

  auto line = [&](const char* what, const ErrorSummary& s, double scale, const char* unit, int decimals) {
    out << "  " << what << ": mean " << fmt(scale * s.mean_abs, decimals) << " " << unit << ", rms "
        << fmt(scale * s.rms, decimals) << " " << unit << ", max " << fmt(scale * s.max_abs, decimals) << " " << unit
        << " (" << s.count << ")\n";
  };
  out << "\nsummary:\n";
  line("frequency error          ", c.frequency_error_hz, 1.0, "Hz", 2);
  line("position error (aligned) ", c.position_error_m, 100.0, "cm", 2);
  line("height error (aligned)   ", c.vertical_error_m, 100.0, "cm", 2);
  line("inter-LED distance error ", c.distance_error_m, 100.0, "cm", 2);
}

}  // namespace vlp::calibration
