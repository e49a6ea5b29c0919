#pragma once
// A survey recording (frames.csv + images + slam.csv, no map.json) fed
// into a SurveyAccumulator: every frame decoded (full frames through the ROI
// extractor, crops directly), no map needed. Decoding is spread over a small
// pool of threads; the result is the same for any number of them, because
// each frame is decoded on its own (a full ROI search per full frame, no
// tracking state between frames) and the accumulator does not depend on
// arrival order.

#include <cstddef>
#include <functional>

#include "calibration/survey_accumulator.h"
#include "core/expected.h"
#include "core/frame_decoder.h"
#include "core/roi_extractor.h"
#include "recording/recording_types.h"

namespace vlp::calibration {

inline constexpr int kMaxDecodeThreads = 64;

struct RecordingSurveyOptions {
  int threads = 1;  // 1..kMaxDecodeThreads
  FrameDecoderConfig decoder;
  RoiExtractorConfig extractor;
  TimeNs max_pose_gap_ns = kDefaultMaxPoseGapNs;
  // Called on the calling thread after each batch of frames: frames done, total.
  std::function<void(std::size_t, std::size_t)> progress;
};

struct RecordingDecodeStats {
  std::size_t frames = 0;       // distinct frame times
  std::size_t images = 0;       // rows of frames.csv
  std::size_t full_frames = 0;  // images that were whole sensor frames
  std::size_t crops = 0;        // crops decoded (ROIs of full frames, or stored crops)
  std::size_t crop_errors = 0;  // crops the decoder refused
};

// Errors: no slam.csv rows (kNotFound, naming the file), SLAM poses whose
// time span does not overlap the frames' at all (kNoSolution, naming both
// spans), an image that cannot be read (its path), or the accumulator's
// limits.
Expected<SurveyAccumulator> survey_from_recording(const Recording& recording, const RecordingSurveyOptions& options,
                                                  RecordingDecodeStats* stats = nullptr);

}  // namespace vlp::calibration
