#pragma once
// A picture of a survey for a person to check before uploading the map
// (the calibration paper's Fig. 9 and 11, but with every detection shown):
// the robot's trajectory, each detection's placement coloured by the LED it
// was merged into (outliers grey crosses, cut-off views orange), the merged
// LEDs with their ids and frequencies, lights seen only cut off, and with a
// reference map its LEDs (aligned into the survey's frame) joined to their
// matches. North (map +y) is up; the grid is 1 m.

#include <filesystem>

#include "calibration/map_comparison.h"
#include "calibration/survey_types.h"
#include "core/expected.h"
#include "core/led_map.h"

namespace vlp::calibration {

inline constexpr int kMinPictureWidthPx = 400;
inline constexpr int kMaxPictureWidthPx = 8000;

struct PictureOptions {
  int width_px = 1600;  // the height follows from the surveyed area
  double margin_m = 0.6;
};

// Writes a PNG. `reference` and `comparison` go together (both or neither).
// Errors: bad options, nothing to draw, or the file cannot be written
// (naming the path).
Status write_survey_picture(const std::filesystem::path& path, const SurveyResult& result,
                            const LedMap* reference = nullptr, const MapComparison* comparison = nullptr,
                            const PictureOptions& options = {});

}  // namespace vlp::calibration
