#pragma once
// A survey in progress: SLAM poses and the detections of each frame come in
// as the robot drives (from a recording, or streamed to the server), and
// finish() turns them into the LED map. Detections are kept raw and placed
// only at finish(), so poses may arrive later than the frames they belong to
// and frames in any order (a decoding worker pool finishes out of order):
// the result depends only on what was added, not on the order.
//
// Thread safety: none; one owner feeds it (the server's survey session, or
// the offline command after its decoding pool).

#include <cstddef>
#include <span>
#include <vector>

#include "calibration/pose_track.h"
#include "calibration/survey_types.h"
#include "core/camera_model.h"
#include "core/detection.h"
#include "core/expected.h"
#include "core/frame_decoder.h"

namespace vlp::calibration {

// Hours of driving with several lights in view at 30 frames/s.
inline constexpr std::size_t kMaxSurveyDetections = 5'000'000;
inline constexpr std::size_t kMaxSurveyFrames = 10'000'000;

class SurveyAccumulator {
 public:
  // Errors: an invalid camera or mount.
  static Expected<SurveyAccumulator> create(const CameraModel& camera, const Mount& mount,
                                            TimeNs max_pose_gap_ns = kDefaultMaxPoseGapNs);

  // base_link in map from the robot's SLAM, strictly increasing in t_ns.
  Status add_slam_pose(TimeNs t_ns, const Pose2& base_link_in_map);

  // Every light the decoder found in one frame (possibly none: the frame
  // still counts), whose row 0 started exposing at frame_t_ns. Exposure
  // instants follow from the camera's rolling shutter. Errors: more than
  // kMaxLightsPerFrame, a non-finite centre, or the survey's limits.
  Status add_detections(TimeNs frame_t_ns, std::span<const Detection> detections);
  // The same from core/frame_decoder.h's output (exposure instants as decoded).
  Status add_frame_observation(const FrameObservation& observation);

  // Cheap enough to call every few seconds: counts, pose coverage, and the
  // spectral peaks so far.
  SurveyStatus status(const PeakFinderConfig& peaks = {}) const;

  // The map and everything behind it (survey_solver.h). Leaves the
  // accumulator as it was: a survey can be finished, looked at, continued.
  Expected<SurveyResult> finish(const SurveyOptions& options) const;

  const CameraModel& camera() const { return camera_; }
  const Mount& mount() const { return mount_; }
  const PoseTrack& track() const { return track_; }
  const std::vector<SurveyDetection>& detections() const { return detections_; }
  std::size_t frames() const { return frames_; }

 private:
  SurveyAccumulator(const CameraModel& camera, const Mount& mount, TimeNs max_pose_gap_ns)
      : camera_(camera), mount_(mount), track_(max_pose_gap_ns) {}
  Status count_frame(TimeNs frame_t_ns, std::size_t lights);

  CameraModel camera_;
  Mount mount_;
  PoseTrack track_;
  std::vector<SurveyDetection> detections_;
  std::size_t frames_ = 0;
  TimeNs first_frame_t_ns_ = 0;
  TimeNs last_frame_t_ns_ = 0;
};

}  // namespace vlp::calibration
