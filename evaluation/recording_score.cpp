#include "evaluation/recording_score.h"

#include <vector>

#include "evaluation/imaging_truth.h"
#include "evaluation/score_table.h"
#include "evaluation/truth_track.h"

namespace vlp::evaluation {

RecordingScore score_recording(const Recording& recording, std::span<const PositionRow> positions,
                               std::span<const DetectionRow> detections) {
  std::vector<TimeNs> frame_times;
  frame_times.reserve(recording.frames.size());
  for (const FrameRow& f : recording.frames) frame_times.push_back(f.t_ns);
  const TruthTrack truth(recording.truth);
  RecordingScore score;
  if (!truth.empty()) score.positions = score_positions(positions, truth, frame_times);
  if (recording.map) {
    auto imaged = imaging_truth(recording);
    if (!imaged) {
      score.warnings.push_back(imaged.error().message + "; detections scored against the stated calibration");
      imaged = ImagingTruth{recording.meta.camera, recording.meta.mount, *recording.map, false, {}};
    }
    score.detections_against_rendered = imaged->rendered;
    DetectionScoreOptions options;
    options.dark_ns = imaged->dark_ns;
    score.detections =
        score_detections(detections, imaged->map, imaged->camera, imaged->mount, truth, frame_times, options);
  }
  return score;
}

std::string format_recording_score(const RecordingScore& score) {
  std::string out;
  for (const std::string& w : score.warnings) out += "warning: " + w + "\n";
  if (score.detections_against_rendered)
    out += "detections scored against the calibration the simulator rendered with\n";
  out += score.positions ? format_position_table(*score.positions)
                         : std::string("positions: not scored (the recording has no truth.csv)\n");
  out += score.detections ? format_detection_table(*score.detections)
                          : std::string("detections: not scored (the recording has no map.json)\n");
  return out;
}

}  // namespace vlp::evaluation
