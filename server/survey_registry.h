#pragma once
// The surveys the server holds: at most one per building, at most
// kMaxSurveys at a time. A survey session's Hello joins (or starts) its
// building's survey; `survey finish --upload`, `survey discard` or idle
// expiry ends it. A survey outlives the connections that feed it, so a robot
// that reconnects carries on where it was (survey_state.h has the rules on
// who may feed it), and the checkpoints in the store outlive the process
// (survey_checkpointer.h restores them at start-up).
//
// Thread safety: all members are safe to call concurrently.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "core/camera_model.h"
#include "server/client_message.h"
#include "server/survey_state.h"

namespace vlp::server {

// Slots: each survey also takes its share of the memory budget
// (survey_budget.h), and an idle one is closed after survey_idle_timeout_s,
// so the slots cannot be held forever.
inline constexpr std::size_t kMaxSurveys = 16;

struct SurveyJoin {
  std::string building;
  SurveyOwner owner = SurveyOwner::restored("", "");
  CameraModel camera;
  Mount mount;
  std::uint64_t session_id = 0;
};

// What a flush has to write: the surveys held now, and the checkpoints of
// the surveys that ended since the last flush, to drop.
struct SurveyCheckpointWork {
  std::vector<std::shared_ptr<SurveyState>> surveys;
  std::vector<std::uint64_t> ended_ids;
};

class SurveyRegistry {
 public:
  // open_gauge (may be null) always holds size(): the metrics' surveys_open.
  explicit SurveyRegistry(SurveyEnvironment environment = {}, std::atomic<std::uint64_t>* open_gauge = nullptr)
      : environment_(std::move(environment)), open_gauge_(open_gauge) {}

  // The building's survey with session_id attached, started if there is
  // none. Refused (fatal, for the HelloReply): kMaxSurveys reached
  // (INVALID_VALUE), the budget used up (SURVEY_FULL), another owner's
  // survey (PERMISSION_DENIED), another camera or mount than the survey
  // started with (INVALID_CAMERA).
  std::variant<std::shared_ptr<SurveyState>, Refusal> join(const SurveyJoin& join);

  // A survey rebuilt from its checkpoint (start-up). False if the building
  // already has one or the slots are full.
  bool adopt(std::shared_ptr<SurveyState> survey);
  // Survey ids go on after the highest one in the store.
  void ids_after(std::uint64_t survey_id);

  // nullptr: no survey of that building.
  std::shared_ptr<SurveyState> find(const std::string& building) const;
  // Ends the survey (`survey finish --upload`, `survey discard`, expiry):
  // drops it from the registry if it is still the building's (not a newer
  // one), so a new survey session starts afresh, refuses its robot from then
  // on, and queues its checkpoint to be dropped by the next flush.
  void end(const std::shared_ptr<SurveyState>& survey, SurveyState::Ending why);
  // Ends every survey whose newest input is at least idle_ns older than
  // now_unix_ns; returns them (for the log).
  std::vector<std::shared_ptr<SurveyState>> expire_idle(std::int64_t now_unix_ns, std::int64_t idle_ns);

  SurveyCheckpointWork checkpoint_work();
  // A flush that failed gives the ids back, for the next one to drop.
  void requeue_ended(const std::vector<std::uint64_t>& ids);

  std::size_t size() const;
  const SurveyEnvironment& environment() const { return environment_; }

 private:
  void publish_size();  // mutex held

  const SurveyEnvironment environment_;
  std::atomic<std::uint64_t>* open_gauge_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<SurveyState>> surveys_;
  std::vector<std::uint64_t> ended_ids_;
  std::uint64_t last_id_ = 0;
};

}  // namespace vlp::server
