#pragma once
// Both scores of one replayed recording: positions against truth.csv and
// detections against the map (and truth, when present).

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "evaluation/detection_score.h"
#include "evaluation/position_score.h"
#include "recording/recording_types.h"

namespace vlp::evaluation {

struct RecordingScore {
  std::optional<PositionScore> positions;    // nullopt without truth.csv
  std::optional<DetectionScore> detections;  // nullopt without map.json
  // Detections were scored against the calibration the simulator rendered
  // with (imaging_truth.h), not the stated one.
  bool detections_against_rendered = false;
  std::vector<std::string> warnings;  // e.g. a rendered calibration that did not parse
};

RecordingScore score_recording(const Recording& recording, std::span<const PositionRow> positions,
                               std::span<const DetectionRow> detections);

// Both tables, or a line saying what could not be scored and why.
std::string format_recording_score(const RecordingScore& score);

}  // namespace vlp::evaluation
