#pragma once
// The surveys the server holds: at most one per building, at most
// kMaxSurveys at a time. A survey session's Hello joins (or starts) its
// building's survey; `survey finish --upload` or `survey discard` ends it.
// A survey outlives the connections that feed it, so a robot that
// reconnects carries on where it was (survey_state.h has the rules on who may feed it).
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

#include "core/camera_model.h"
#include "server/client_message.h"
#include "server/survey_state.h"

namespace vlp::server {

// Each survey holds its detections in memory (up to
// calibration::kMaxSurveyDetections); this bounds the sum.
inline constexpr std::size_t kMaxSurveys = 16;

struct SurveyJoin {
  std::string building;
  std::string robot_id;
  CameraModel camera;
  Mount mount;
  std::uint64_t session_id = 0;
};

class SurveyRegistry {
 public:
  // open_gauge (may be null) always holds size(): the metrics' surveys_open.
  explicit SurveyRegistry(std::atomic<std::uint64_t>* open_gauge = nullptr) : open_gauge_(open_gauge) {}

  // The building's survey with session_id attached, started if there is
  // none. Refused (fatal, for the HelloReply): kMaxSurveys reached, another
  // robot's survey, another camera or mount than the survey started with.
  std::variant<std::shared_ptr<SurveyState>, Refusal> join(const SurveyJoin& join);

  // nullptr: no survey of that building.
  std::shared_ptr<SurveyState> find(const std::string& building) const;
  // Ends the survey (`survey finish --upload`, `survey discard`): drops it
  // from the registry if it is still the building's (not a newer one), so
  // a new survey session starts afresh, and refuses its robot from then on.
  void end(const std::shared_ptr<SurveyState>& survey, SurveyState::Ending why);
  std::size_t size() const;

 private:
  void publish_size();  // mutex held

  std::atomic<std::uint64_t>* open_gauge_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<SurveyState>> surveys_;
};

}  // namespace vlp::server
