#include "server/survey_state.h"

#include <ctime>
#include <string>
#include <utility>

namespace vlp::server {
namespace {

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

storage::SurveyFrameRow frame_row(std::uint64_t seq, const FrameObservation& observation) {
  storage::SurveyFrameRow row;
  row.seq = seq;
  row.t_ns = observation.t_ns;
  row.lights.reserve(observation.lights.size());
  for (const DecodedLight& l : observation.lights) {
    storage::SurveyLightRow light{l.exposure_t_ns, l.detection};
    light.detection.led_id.reset();
    row.lights.push_back(light);
  }
  return row;
}

FrameObservation observation_of(const storage::SurveyFrameRow& row) {
  FrameObservation o;
  o.t_ns = row.t_ns;
  o.lights.reserve(row.lights.size());
  for (const storage::SurveyLightRow& l : row.lights) {
    DecodedLight light;
    light.detection = l.detection;
    light.exposure_t_ns = l.exposure_t_ns;
    o.lights.push_back(light);
  }
  return o;
}

}  // namespace

Expected<std::shared_ptr<SurveyState>> SurveyState::create(Identity identity, const CameraModel& camera,
                                                           const Mount& mount, SurveyEnvironment environment) {
  Expected<calibration::SurveyAccumulator> accumulator = calibration::SurveyAccumulator::create(camera, mount);
  if (!accumulator) return accumulator.error();
  std::shared_ptr<SurveyState> survey(
      new SurveyState(std::move(identity), std::move(*accumulator), std::move(environment)));
  survey->started_unix_ns_ = survey->now_unix_ns();
  survey->last_input_unix_ns_ = survey->started_unix_ns_;
  return survey;
}

Expected<std::shared_ptr<SurveyState>> SurveyState::restore(const storage::StoredSurvey& stored,
                                                            SurveyEnvironment environment) {
  const storage::SurveyCheckpointHeader& h = stored.header;
  Identity identity{h.survey_id, h.building, SurveyOwner::restored(h.robot_id, h.owner_key)};
  Expected<std::shared_ptr<SurveyState>> created =
      create(std::move(identity), h.camera, h.mount, std::move(environment));
  if (!created) return created.error();
  SurveyState& s = **created;
  std::lock_guard lock(s.mutex_);
  // Through the same checks as live input, so a restored survey is the one
  // that was checkpointed, distance driven and budget included.
  for (const storage::SurveyPoseRow& p : stored.poses) {
    if (Status st = s.check_room(kSurveyPoseBytes); !st) return st.error();
    if (Status st = s.accumulator_.add_slam_pose(p.t_ns, p.base_link_in_map); !st) {
      return make_error(st.error().code, "stored SLAM pose: " + st.error().message);
    }
    s.count_distance(p.base_link_in_map);
  }
  for (const storage::SurveyFrameRow& f : stored.frames) {
    if (Status st = s.check_room(survey_frame_bytes(f.lights.size())); !st) return st.error();
    if (Status st = s.accumulator_.add_frame_observation(observation_of(f)); !st) {
      return make_error(st.error().code, "stored frame " + std::to_string(f.seq) + ": " + st.error().message);
    }
    s.next_frame_seq_ = f.seq + 1;
  }
  s.started_unix_ns_ = h.started_unix_ns;
  s.last_input_unix_ns_ = stored.last_input_unix_ns;
  s.header_stored_ = true;
  s.restored_ = true;
  return created;
}

SurveyState::SurveyState(Identity identity, calibration::SurveyAccumulator accumulator,
                         SurveyEnvironment environment)
    : identity_(std::move(identity)), environment_(std::move(environment)), accumulator_(std::move(accumulator)) {}

SurveyState::~SurveyState() {
  // A survey dropped without end() (a refused restore, a test) still gives
  // its bytes back.
  if (environment_.budget && !ended_) environment_.budget->release(held_bytes_);
}

std::int64_t SurveyState::now_unix_ns() const {
  return environment_.now_unix_ns ? environment_.now_unix_ns() : realtime_ns();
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
  if (ended_) return;
  attached_session_ = session_id;
  // A robot that comes back is not idle, even before its first input.
  last_input_unix_ns_ = now_unix_ns();
}

void SurveyState::detach(std::uint64_t session_id) {
  std::lock_guard lock(mutex_);
  if (attached_session_ == session_id) attached_session_.reset();
}

void SurveyState::end(Ending why) {
  std::lock_guard lock(mutex_);
  if (ended_) return;
  ended_ = why;
  attached_session_.reset();
  if (environment_.budget) environment_.budget->release(held_bytes_);
  // The accumulator stays for an admin request still running on it; the
  // checkpoint rows waiting are not needed any more.
  unstored_poses_ = {};
  unstored_frames_ = {};
}

bool SurveyState::ended() const {
  std::lock_guard lock(mutex_);
  return ended_.has_value();
}

Status SurveyState::check_attached(std::uint64_t session_id) const {
  if (ended_) {
    const char* how = *ended_ == Ending::kUploaded    ? "finished and uploaded"
                      : *ended_ == Ending::kDiscarded ? "discarded by an operator"
                                                      : "closed after too long without input";
    return make_error(ErrorCode::kInvalidArgument, "the survey of '" + building() + "' was " + how +
                                                       "; a new survey session starts a new survey");
  }
  if (attached_session_ == session_id) return Status::Ok();
  return make_error(ErrorCode::kInvalidArgument, "session " + std::to_string(session_id) +
                                                     " no longer feeds the survey of '" + building() +
                                                     "': a newer session of robot '" + robot_id() + "' took over");
}

Status SurveyState::check_room(std::uint64_t bytes) {
  if (unstored_poses_.size() + unstored_frames_.size() >= kMaxUncheckpointedInputs) {
    return make_error(ErrorCode::kLimitExceeded,
                      "the survey of '" + building() + "' has " + std::to_string(kMaxUncheckpointedInputs) +
                          " inputs waiting for its checkpoint (the store is failing: see the server's log)");
  }
  if (environment_.budget) {
    if (Status s = environment_.budget->reserve(held_bytes_, bytes); !s) {
      return make_error(s.error().code, "survey of '" + building() + "': " + s.error().message);
    }
  }
  held_bytes_ += bytes;
  return Status::Ok();
}

void SurveyState::count_distance(const Pose2& pose) {
  const Eigen::Vector2d xy(pose.x_m, pose.y_m);
  if (!last_counted_xy_m_) {
    last_counted_xy_m_ = xy;
  } else if (const double step = (xy - *last_counted_xy_m_).norm(); step >= kDistanceStepM) {
    distance_driven_m_ += step;
    last_counted_xy_m_ = xy;
  }
}

Status SurveyState::add_slam_pose(std::uint64_t session_id, TimeNs t_ns, const Pose2& pose) {
  std::lock_guard lock(mutex_);
  if (Status s = check_attached(session_id); !s) return s;
  if (Status s = check_room(kSurveyPoseBytes); !s) return s;
  if (Status s = accumulator_.add_slam_pose(t_ns, pose); !s) {
    held_bytes_ -= kSurveyPoseBytes;
    if (environment_.budget) environment_.budget->release(kSurveyPoseBytes);
    return make_error(s.error().code, "SlamPose: " + s.error().message);
  }
  count_distance(pose);
  unstored_poses_.push_back(storage::SurveyPoseRow{t_ns, pose});
  last_input_unix_ns_ = now_unix_ns();
  return Status::Ok();
}

Status SurveyState::add_frame(std::uint64_t session_id, const FrameObservation& observation) {
  std::lock_guard lock(mutex_);
  if (Status s = check_attached(session_id); !s) return s;
  const std::uint64_t bytes = survey_frame_bytes(observation.lights.size());
  if (Status s = check_room(bytes); !s) return s;
  if (Status s = accumulator_.add_frame_observation(observation); !s) {
    held_bytes_ -= bytes;
    if (environment_.budget) environment_.budget->release(bytes);
    return s;
  }
  unstored_frames_.push_back(frame_row(next_frame_seq_++, observation));
  last_input_unix_ns_ = now_unix_ns();
  return Status::Ok();
}

SurveyProgress SurveyState::progress() const {
  std::lock_guard lock(mutex_);
  SurveyProgress p;
  p.status = accumulator_.status();
  p.distance_driven_m = distance_driven_m_;
  p.robot_id = robot_id();
  p.robot_connected = attached_session_.has_value();
  p.held_bytes = held_bytes_;
  p.last_input_unix_ns = last_input_unix_ns_;
  p.restored = restored_;
  return p;
}

std::string SurveyState::welcome() const {
  std::lock_guard lock(mutex_);
  std::string text = "welcome; frames and SLAM poses go into the survey of '" + building() + "'";
  const std::size_t frames = accumulator_.frames();
  const std::size_t poses = accumulator_.track().size();
  if (frames + poses == 0) return text;
  text += std::string(restored_ ? " (resumed after a server restart: " : " (") + std::to_string(frames) +
          " frames and " + std::to_string(poses) + " SLAM poses so far";
  if (poses > 0) text += ", the last pose at t_ns " + std::to_string(accumulator_.track().last_t_ns());
  return text + ")";
}

std::int64_t SurveyState::last_input_unix_ns() const {
  std::lock_guard lock(mutex_);
  return last_input_unix_ns_;
}

Expected<calibration::SurveyResult> SurveyState::finish(const calibration::SurveyOptions& options,
                                                        const std::function<void()>& before_solve) const {
  std::optional<calibration::SurveyAccumulator> copy;
  {
    std::lock_guard lock(mutex_);
    const std::size_t poses = accumulator_.track().size();
    if (poses == 0) {
      return make_error(ErrorCode::kNotFound, "the survey of '" + building() + "' has no SLAM poses (" +
                                                  std::to_string(accumulator_.frames()) + " frames); robot '" +
                                                  robot_id() + "' must send SlamPose while it drives");
    }
    if (poses < kMinSurveyPoses) {
      return make_error(ErrorCode::kNoSolution, "the survey of '" + building() + "' has " + std::to_string(poses) +
                                                    " SLAM pose; at least " + std::to_string(kMinSurveyPoses) +
                                                    " around the frames are needed to place any light");
    }
    // A copy (a memcpy of its vectors) rather than the solver under the
    // lock: a solve takes seconds on a long survey, and the robot's frames
    // would wait for it.
    copy.emplace(accumulator_);
  }
  if (before_solve) before_solve();
  return copy->finish(options);
}

std::optional<storage::SurveyCheckpointAppend> SurveyState::checkpoint_batch() const {
  std::lock_guard lock(mutex_);
  if (ended_) return std::nullopt;
  if (header_stored_ && unstored_poses_.empty() && unstored_frames_.empty()) return std::nullopt;
  storage::SurveyCheckpointAppend batch;
  batch.create = !header_stored_;
  storage::SurveyCheckpointHeader& h = batch.header;
  h.survey_id = identity_.survey_id;
  h.building = identity_.building;
  h.robot_id = identity_.owner.robot_id();
  h.owner_key = identity_.owner.key();
  h.camera = accumulator_.camera();
  h.mount = accumulator_.mount();
  h.started_unix_ns = started_unix_ns_;
  batch.poses = unstored_poses_;
  batch.frames = unstored_frames_;
  batch.last_input_unix_ns = last_input_unix_ns_;
  return batch;
}

void SurveyState::checkpoint_committed(const storage::SurveyCheckpointAppend& batch) {
  std::lock_guard lock(mutex_);
  if (ended_) return;
  header_stored_ = true;
  // Input only ever joins at the back, so what was written is the front.
  unstored_poses_.erase(unstored_poses_.begin(),
                        unstored_poses_.begin() + static_cast<std::ptrdiff_t>(batch.poses.size()));
  unstored_frames_.erase(unstored_frames_.begin(),
                         unstored_frames_.begin() + static_cast<std::ptrdiff_t>(batch.frames.size()));
}

}  // namespace vlp::server
