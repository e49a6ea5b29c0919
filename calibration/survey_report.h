#pragma once
// Plain-text reports for a person at a terminal: what a survey found
// (LEDs, frequencies, statistics, inter-LED distances, warnings) and how it
// compares with a reference map. Shared by `vlp-admin calibrate` and,
// later, `vlp-admin survey finish`.

#include <ostream>

#include "calibration/map_comparison.h"
#include "calibration/survey_types.h"

namespace vlp::calibration {

void print_survey_report(std::ostream& out, const SurveyResult& result);
void print_comparison_report(std::ostream& out, const MapComparison& comparison);

}  // namespace vlp::calibration
