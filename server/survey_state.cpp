#include "server/survey_state.h"

#include <string>
#include <utility>

namespace vlp::server {

Expected<std::shared_ptr<SurveyState>> SurveyState::create(std::string building, std::string robot_id,
                                                           const CameraModel& camera, const Mount& mount) {
  Expected<calibration::SurveyAccumulator> accumulator = calibration::SurveyAccumulator::create(camera, mount);
  if (!accumulator) return accumulator.error();
  return std::shared_ptr<SurveyState>(
      new SurveyState(std::move(building), std::move(robot_id), std::move(*accumulator)));
}

bool SurveyState::same_rig(const CameraModel& c, const Mount& m) const {
  // Immutable after create(): no lock needed.
  const CameraModel& a = accumulator_.camera();
  const Mount& b = accumulator_.mount();
  return a.width_px == c.width_px && a.height_px == c.height_px && a.fx_px == c.fx_px && a.fy_px == c.fy_px &&
         a.cx_px == c.cx_px && a.cy_px == c.cy_px && a.distortion == c.distortion &&
         a.line_time_s == c.line_time_s && a.exposure_s == c.exposure_s && b.rotation == m.rotation &&
         b.translation_m == m.translation_m;
}

void SurveyState::attach(std::uint64_t session_id) {
  std::lock_guard lock(mutex_);
  if (!ended_) attached_session_ = session_id;
}

void SurveyState::detach(std::uint64_t session_id) {
  std::lock_guard lock(mutex_);
  if (attached_session_ == session_id) attached_session_.reset();
}

void SurveyState::end(Ending why) {
  std::lock_guard lock(mutex_);
  ended_ = why;
  attached_session_.reset();
}

Status SurveyState::check_attached(std::uint64_t session_id) const {
  if (ended_) {
    const char* how = *ended_ == Ending::kUploaded ? "finished and uploaded" : "discarded by an operator";
    return make_error(ErrorCode::kInvalidArgument, "the survey of '" + building_ + "' was " + how +
                                                       "; a new survey session starts a new survey");
  }
  if (attached_session_ == session_id) return Status::Ok();
  return make_error(ErrorCode::kInvalidArgument, "session " + std::to_string(session_id) +
                                                     " no longer feeds the survey of '" + building_ +
                                                     "': a newer session of robot '" + robot_id_ + "' took over");
}

Status SurveyState::add_slam_pose(std::uint64_t session_id, TimeNs t_ns, const Pose2& pose) {
  std::lock_guard lock(mutex_);
  if (Status s = check_attached(session_id); !s) return s;
  if (Status s = accumulator_.add_slam_pose(t_ns, pose); !s) {
    return make_error(s.error().code, "SlamPose: " + s.error().message);
  }
  const Eigen::Vector2d xy(pose.x_m, pose.y_m);
  if (!last_counted_xy_m_) {
    last_counted_xy_m_ = xy;
  } else if (const double step = (xy - *last_counted_xy_m_).norm(); step >= kDistanceStepM) {
    distance_driven_m_ += step;
    last_counted_xy_m_ = xy;
  }
  return Status::Ok();
}

Status SurveyState::add_frame(std::uint64_t session_id, const FrameObservation& observation) {
  std::lock_guard lock(mutex_);
  if (Status s = check_attached(session_id); !s) return s;
  return accumulator_.add_frame_observation(observation);
}

SurveyProgress SurveyState::progress() const {
  std::lock_guard lock(mutex_);
  SurveyProgress p;
  p.status = accumulator_.status();
  p.distance_driven_m = distance_driven_m_;
  p.robot_id = robot_id_;
  p.robot_connected = attached_session_.has_value();
  return p;
}

Expected<calibration::SurveyResult> SurveyState::finish(const calibration::SurveyOptions& options) const {
  std::lock_guard lock(mutex_);
  const std::size_t poses = accumulator_.track().size();
  if (poses == 0) {
    return make_error(ErrorCode::kNotFound, "the survey of '" + building_ + "' has no SLAM poses (" +
                                                std::to_string(accumulator_.frames()) +
                                                " frames); robot '" + robot_id_ +
                                                "' must send SlamPose while it drives");
  }
  if (poses < kMinSurveyPoses) {
    return make_error(ErrorCode::kNoSolution, "the survey of '" + building_ + "' has " + std::to_string(poses) +
                                                  " SLAM pose; at least " + std::to_string(kMinSurveyPoses) +
                                                  " around the frames are needed to place any light");
  }
  return accumulator_.finish(options);
}

}  // namespace vlp::server
