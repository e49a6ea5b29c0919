#pragma once
// One building's survey held by the server: the SurveyAccumulator of
// calibration/ (the same one `vlp-admin calibrate` fills from a recording),
// fed by the survey sessions of one robot, finished by an admin request.
//
// Who may feed it: the robot that started it, with the camera and mount it
// started with (the accumulator places every light through one camera
// model, and one SLAM track cannot interleave two robots' poses). The robot
// may reconnect any number of times and carry on: the survey is keyed by
// building, not by connection, and its SLAM track keeps the time order
// across sessions. The newest session of the robot is the attached one;
// input from a session it superseded (a connection the robot has already
// given up on) is refused.
//
// Thread safety: every method may be called from any thread (one mutex).
// finish() holds it while the solver runs (well under a second for the
// standard survey), so this survey's frames wait meanwhile; other
// buildings' sessions do not.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "calibration/survey_accumulator.h"
#include "calibration/survey_types.h"
#include "core/camera_model.h"
#include "core/expected.h"
#include "core/frame_decoder.h"
#include "core/pose.h"

namespace vlp::server {

// Fewer SLAM poses than this cannot place anything (a light is placed by
// interpolating between two poses around its exposure).
inline constexpr std::size_t kMinSurveyPoses = 2;
// distance_driven_m counts the path in steps of at least this much, so SLAM
// jitter of a standing or slow robot does not add up to metres.
inline constexpr double kDistanceStepM = 0.25;

struct SurveyProgress {
  calibration::SurveyStatus status;
  double distance_driven_m = 0.0;
  std::string robot_id;
  bool robot_connected = false;
};

class SurveyState {
 public:
  // Errors: an invalid camera or mount (kInvalidArgument).
  static Expected<std::shared_ptr<SurveyState>> create(std::string building, std::string robot_id,
                                                       const CameraModel& camera, const Mount& mount);

  const std::string& building() const { return building_; }
  const std::string& robot_id() const { return robot_id_; }
  // Exactly the camera and mount the survey was started with.
  bool same_rig(const CameraModel& camera, const Mount& mount) const;

  // Makes session_id the one that feeds the survey (the newest wins).
  void attach(std::uint64_t session_id);
  // The session ended; a no-op if a newer one has taken over.
  void detach(std::uint64_t session_id);
  // Why a survey ended, for the refusal its robot gets afterwards.
  enum class Ending { kUploaded, kDiscarded };
  // All further input is refused.
  void end(Ending why);

  // Errors: a superseded session (kInvalidArgument), a pose not after the
  // previous one of this survey (kOutOfOrder, naming both times), the
  // accumulator's limits.
  Status add_slam_pose(std::uint64_t session_id, TimeNs t_ns, const Pose2& base_link_in_map);
  Status add_frame(std::uint64_t session_id, const FrameObservation& observation);

  SurveyProgress progress() const;

  // The accumulator's finish(); it stays as it was, so a survey can be
  // finished, looked at, and driven on. Errors: no SLAM poses or fewer than
  // kMinSurveyPoses (kNotFound / kNoSolution, before the solver runs), and
  // the solver's own (no detections, poses that cover none of them, ...).
  Expected<calibration::SurveyResult> finish(const calibration::SurveyOptions& options) const;

 private:
  SurveyState(std::string building, std::string robot_id, calibration::SurveyAccumulator accumulator)
      : building_(std::move(building)), robot_id_(std::move(robot_id)), accumulator_(std::move(accumulator)) {}
  Status check_attached(std::uint64_t session_id) const;  // mutex held

  const std::string building_;
  const std::string robot_id_;
  mutable std::mutex mutex_;
  calibration::SurveyAccumulator accumulator_;
  std::optional<std::uint64_t> attached_session_;
  std::optional<Ending> ended_;
  std::optional<Eigen::Vector2d> last_counted_xy_m_;
  double distance_driven_m_ = 0.0;
};

}  // namespace vlp::server
