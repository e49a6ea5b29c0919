#pragma once
// Plain-text tables of scores, as vlp-replay --score and vlp-eval print them.

#include <string>

#include "evaluation/detection_score.h"
#include "evaluation/position_score.h"

namespace vlp::evaluation {

// One row per source: count, coverage, horizontal error mean / median / p90
// / max in cm, yaw error mean / p90 in degrees.
std::string format_position_table(const PositionScore& score);
// Id counts, then frequency error median / p90 / max per LED and overall.
std::string format_detection_table(const DetectionScore& score);

}  // namespace vlp::evaluation
