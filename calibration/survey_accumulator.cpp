#include "calibration/survey_accumulator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "calibration/survey_solver.h"

namespace vlp::calibration {

Expected<SurveyAccumulator> SurveyAccumulator::create(const CameraModel& camera, const Mount& mount,
                                                      TimeNs max_pose_gap_ns) {
  if (Status s = validate(camera); !s) return s.error();
  if (Status s = validate(mount); !s) return s.error();
  if (max_pose_gap_ns <= 0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "maximum SLAM pose gap " + std::to_string(max_pose_gap_ns) + " ns must be positive");
  }
  return SurveyAccumulator(camera, mount, max_pose_gap_ns);
}

Status SurveyAccumulator::add_slam_pose(TimeNs t_ns, const Pose2& base_link_in_map) {
  return track_.add(t_ns, base_link_in_map);
}

Status SurveyAccumulator::count_frame(TimeNs frame_t_ns, std::size_t lights) {
  if (lights > kMaxLightsPerFrame) {
    return make_error(ErrorCode::kLimitExceeded, "frame at t_ns " + std::to_string(frame_t_ns) + " has " +
                                                     std::to_string(lights) + " lights, more than " +
                                                     std::to_string(kMaxLightsPerFrame));
  }
  if (frames_ >= kMaxSurveyFrames) {
    return make_error(ErrorCode::kLimitExceeded, "more than " + std::to_string(kMaxSurveyFrames) + " survey frames");
  }
  if (detections_.size() + lights > kMaxSurveyDetections) {
    return make_error(ErrorCode::kLimitExceeded,
                      "more than " + std::to_string(kMaxSurveyDetections) + " detections in one survey");
  }
  first_frame_t_ns_ = frames_ == 0 ? frame_t_ns : std::min(first_frame_t_ns_, frame_t_ns);
  last_frame_t_ns_ = frames_ == 0 ? frame_t_ns : std::max(last_frame_t_ns_, frame_t_ns);
  ++frames_;
  return Status::Ok();
}

Status SurveyAccumulator::add_detections(TimeNs frame_t_ns, std::span<const Detection> detections) {
  for (const Detection& d : detections) {
    if (!std::isfinite(d.u_px) || !std::isfinite(d.v_px) || !std::isfinite(d.diameter_px) ||
        !std::isfinite(d.frequency_hz)) {
      return make_error(ErrorCode::kInvalidArgument,
                        "detection in the frame at t_ns " + std::to_string(frame_t_ns) + " has a non-finite value");
    }
  }
  if (Status s = count_frame(frame_t_ns, detections.size()); !s) return s;
  for (const Detection& d : detections) {
    const TimeNs exposure_t_ns = frame_t_ns + s_to_ns(camera_.row_mid_exposure_s(d.v_px));
    detections_.push_back(SurveyDetection{frame_t_ns, exposure_t_ns, d});
  }
  return Status::Ok();
}

Status SurveyAccumulator::add_frame_observation(const FrameObservation& observation) {
  for (const DecodedLight& l : observation.lights) {
    if (!std::isfinite(l.detection.u_px) || !std::isfinite(l.detection.v_px) ||
        !std::isfinite(l.detection.diameter_px) || !std::isfinite(l.detection.frequency_hz)) {
      return make_error(ErrorCode::kInvalidArgument, "detection in the frame at t_ns " +
                                                         std::to_string(observation.t_ns) + " has a non-finite value");
    }
  }
  if (Status s = count_frame(observation.t_ns, observation.lights.size()); !s) return s;
  for (const DecodedLight& l : observation.lights) {
    detections_.push_back(SurveyDetection{observation.t_ns, l.exposure_t_ns, l.detection});
  }
  return Status::Ok();
}

SurveyStatus SurveyAccumulator::status(const PeakFinderConfig& peaks) const {
  SurveyStatus s;
  s.frames = frames_;
  s.detections = detections_.size();
  s.poses = track_.size();
  s.first_frame_t_ns = first_frame_t_ns_;
  s.last_frame_t_ns = last_frame_t_ns_;
  s.first_pose_t_ns = track_.first_t_ns();
  s.last_pose_t_ns = track_.last_t_ns();
  std::vector<FrequencySample> samples;
  for (const SurveyDetection& d : detections_) {
    if (d.detection.kind != LightKind::kModulated) continue;
    ++s.modulated;
    if (track_.at(d.exposure_t_ns)) ++s.modulated_with_pose;
    if (d.detection.frequency_hz > 0.0 && d.detection.confidence > 0.0) {
      samples.push_back(FrequencySample{d.detection.frequency_hz, d.detection.frequency_sigma_hz, d.detection.confidence});
    }
  }
  // Sorted, so that the spectrum does not depend on arrival order.
  std::sort(samples.begin(), samples.end(), [](const FrequencySample& a, const FrequencySample& b) {
    return a.frequency_hz < b.frequency_hz;
  });
  PeakFinderConfig config = peaks;
  config.line_time_s = camera_.line_time_s;
  if (auto found = find_frequency_peaks(samples, config); found.ok()) {
    for (const auto& p : *found) s.frequencies_hz.push_back(p.frequency_hz);
  }
  return s;
}

Expected<SurveyResult> SurveyAccumulator::finish(const SurveyOptions& options) const {
  return solve_survey(detections_, frames_, track_, camera_, mount_, options);
}

}  // namespace vlp::calibration
