#pragma once
// One building's survey held by the server: the SurveyAccumulator of
// calibration/ (the same one `vlp-admin calibrate` fills from a recording),
// fed by the survey sessions of one owner, finished by an admin request.
//
// Who may feed it: its owner (survey_owner.h: the robot id and the
// credential its first session authenticated with), with the camera and
// mount it started with (the accumulator places every light through one
// camera model, and one SLAM track cannot interleave two robots' poses). The
// robot may reconnect any number of times and carry on, also after a server
// restart: the survey is keyed by building, not by connection, its SLAM
// track keeps the time order across sessions, and what it took in is
// checkpointed to the store (survey_checkpointer.h). The newest session of
// the owner is the attached one; input from a session it superseded (a
// connection the robot has already given up on) is refused.
//
// Memory: every input is counted against the server's SurveyBudget (one
// budget for all surveys, a cap per survey) before it is kept; input over
// either is refused with kLimitExceeded, and an ended survey gives its bytes
// back.
//
// Thread safety: every method may be called from any thread (one mutex).
// finish() holds the mutex only while it copies the accumulator; the solver
// runs on the copy, so the survey's robot goes on feeding it meanwhile.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "calibration/survey_accumulator.h"
#include "calibration/survey_types.h"
#include "core/camera_model.h"
#include "core/expected.h"
#include "core/frame_decoder.h"
#include "core/pose.h"
#include "server/survey_budget.h"
#include "server/survey_owner.h"
#include "storage/survey_checkpoint.h"

namespace vlp::server {

// Fewer SLAM poses than this cannot place anything (a light is placed by
// interpolating between two poses around its exposure).
inline constexpr std::size_t kMinSurveyPoses = 2;
// distance_driven_m counts the path in steps of at least this much, so SLAM
// jitter of a standing or slow robot does not add up to metres.
inline constexpr double kDistanceStepM = 0.25;
// Inputs taken in but not yet in the checkpoint; beyond it input is refused
// (the store has been failing for minutes: at 30 frames and 100 poses a
// second this is ~25 minutes of driving that a crash would lose).
inline constexpr std::size_t kMaxUncheckpointedInputs = 200'000;

struct SurveyProgress {
  calibration::SurveyStatus status;
  double distance_driven_m = 0.0;
  std::string robot_id;
  bool robot_connected = false;
  std::uint64_t held_bytes = 0;         // counted against the budget
  std::int64_t last_input_unix_ns = 0;  // the newest accepted input (or join)
  bool restored = false;                // resumed from a checkpoint at start-up
};

// What a survey shares with the others: the memory budget and the wall clock
// (tests pin it). Both outlive every survey.
struct SurveyEnvironment {
  SurveyBudget* budget = nullptr;  // nullptr: nothing is counted (unit tests)
  std::function<std::int64_t()> now_unix_ns;  // empty: CLOCK_REALTIME
};

class SurveyState {
 public:
  struct Identity {
    std::uint64_t survey_id = 0;  // its checkpoint's id in the store
    std::string building;
    SurveyOwner owner = SurveyOwner::restored("", "");
  };

  // Errors: an invalid camera or mount (kInvalidArgument).
  static Expected<std::shared_ptr<SurveyState>> create(Identity identity, const CameraModel& camera,
                                                       const Mount& mount, SurveyEnvironment environment = {});
  // The survey a checkpoint holds, not attached to any session, its rows
  // counted as already stored. Errors: a camera or mount, or rows, that the
  // accumulator refuses; the budget.
  static Expected<std::shared_ptr<SurveyState>> restore(const storage::StoredSurvey& stored,
                                                        SurveyEnvironment environment = {});
  ~SurveyState();
  SurveyState(const SurveyState&) = delete;
  SurveyState& operator=(const SurveyState&) = delete;

  std::uint64_t survey_id() const { return identity_.survey_id; }
  const std::string& building() const { return identity_.building; }
  const std::string& robot_id() const { return identity_.owner.robot_id(); }
  const SurveyOwner& owner() const { return identity_.owner; }
  // Exactly the camera and mount the survey was started with.
  bool same_rig(const CameraModel& camera, const Mount& mount) const;

  // Makes session_id the one that feeds the survey (the newest wins).
  void attach(std::uint64_t session_id);
  // The session ended; a no-op if a newer one has taken over.
  void detach(std::uint64_t session_id);
  // Why a survey ended, for the refusal its robot gets afterwards.
  enum class Ending { kUploaded, kDiscarded, kExpired };
  // All further input is refused and the survey's bytes go back to the budget.
  void end(Ending why);
  bool ended() const;

  // Errors: a superseded session (kInvalidArgument), a pose not after the
  // previous one of this survey (kOutOfOrder, naming both times), the
  // budget, the checkpoint far behind and the accumulator's limits
  // (kLimitExceeded).
  Status add_slam_pose(std::uint64_t session_id, TimeNs t_ns, const Pose2& base_link_in_map);
  Status add_frame(std::uint64_t session_id, const FrameObservation& observation);

  SurveyProgress progress() const;
  // The HelloReply's message: what the survey holds already, so that a robot
  // back after a reconnect or a server restart knows where it stands (its
  // next SlamPose must come after the last one named).
  std::string welcome() const;
  std::int64_t last_input_unix_ns() const;

  // The accumulator's finish() on a copy of it, taken under the mutex; the
  // solver runs without it. A survey can be finished, looked at, and driven
  // on. Errors: no SLAM poses or fewer than kMinSurveyPoses (kNotFound /
  // kNoSolution, before the solver runs), and the solver's own (no
  // detections, poses that cover none of them, ...). before_solve (tests)
  // runs between the copy and the solver, without the mutex.
  Expected<calibration::SurveyResult> finish(const calibration::SurveyOptions& options,
                                             const std::function<void()>& before_solve = {}) const;

  // What the survey took in since the last committed checkpoint (with its
  // header until a flush that created it has committed); nullopt when there
  // is nothing to write or the survey has ended. Copies: the survey goes on
  // taking input while the flush writes.
  std::optional<storage::SurveyCheckpointAppend> checkpoint_batch() const;
  // The batch is in the store: forget that much of what waits.
  void checkpoint_committed(const storage::SurveyCheckpointAppend& batch);

 private:
  SurveyState(Identity identity, calibration::SurveyAccumulator accumulator, SurveyEnvironment environment);
  Status check_attached(std::uint64_t session_id) const;  // mutex held
  Status check_room(std::uint64_t bytes);                 // mutex held; reserves on success
  void count_distance(const Pose2& pose);                 // mutex held
  std::int64_t now_unix_ns() const;

  const Identity identity_;
  const SurveyEnvironment environment_;
  std::int64_t started_unix_ns_ = 0;
  bool restored_ = false;
  mutable std::mutex mutex_;
  calibration::SurveyAccumulator accumulator_;
  std::optional<std::uint64_t> attached_session_;
  std::optional<Ending> ended_;
  std::optional<Eigen::Vector2d> last_counted_xy_m_;
  double distance_driven_m_ = 0.0;
  std::uint64_t held_bytes_ = 0;
  std::int64_t last_input_unix_ns_ = 0;
  // The checkpoint's side: rows taken in and not yet committed.
  bool header_stored_ = false;
  std::uint64_t next_frame_seq_ = 0;
  std::vector<storage::SurveyPoseRow> unstored_poses_;
  std::vector<storage::SurveyFrameRow> unstored_frames_;
};

}  // namespace vlp::server
