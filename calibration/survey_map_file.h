#pragma once
// A surveyed map in the map-file format (recording/map_file.h), with the
// survey's statistics as extra keys that every map reader ignores: per LED
// a "survey" object (detections used, spread, frequency spread), and at the
// top a "survey" summary. The file uploads as it is.

#include <filesystem>
#include <string>

#include "calibration/survey_types.h"
#include "core/expected.h"

namespace vlp::calibration {

std::string survey_map_json(const SurveyResult& result);

// Validates the map, then writes atomically (a reader never sees half a
// file). Errors name the path.
Status write_survey_map(const std::filesystem::path& path, const SurveyResult& result);

}  // namespace vlp::calibration
