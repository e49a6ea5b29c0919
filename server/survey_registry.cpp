#include "server/survey_registry.h"

#include <algorithm>
#include <ctime>

namespace vlp::server {
namespace {

Refusal refuse(v1::ResultCode code, std::string message) { return Refusal{code, std::move(message), 0, true}; }

}  // namespace

std::variant<std::shared_ptr<SurveyState>, Refusal> SurveyRegistry::join(const SurveyJoin& join) {
  std::lock_guard lock(mutex_);
  auto it = surveys_.find(join.building);
  if (it == surveys_.end()) {
    if (surveys_.size() >= kMaxSurveys) {
      return refuse(v1::RESULT_CODE_INVALID_VALUE, "the server already holds " + std::to_string(kMaxSurveys) +
                                                       " surveys (at most " + std::to_string(kMaxSurveys) +
                                                       "); finish one before surveying '" + join.building + "'");
    }
    if (const SurveyBudget* budget = environment_.budget; budget && budget->used_bytes() >= budget->total_bytes()) {
      return refuse(v1::RESULT_CODE_SURVEY_FULL,
                    "the surveys in progress use all of the server's survey memory budget (" +
                        std::to_string(budget->total_bytes()) +
                        " bytes, survey_memory_budget_bytes); finish or discard one before surveying '" +
                        join.building + "'");
    }
    // Ids only grow, also across restarts (they start from the wall clock's
    // milliseconds), so a new survey never takes a stale checkpoint's id.
    const std::int64_t now_ns = environment_.now_unix_ns ? environment_.now_unix_ns() : [] {
      timespec ts{};
      ::clock_gettime(CLOCK_REALTIME, &ts);
      return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
    }();
    last_id_ = std::max<std::uint64_t>(last_id_ + 1, static_cast<std::uint64_t>(std::max<std::int64_t>(now_ns / 1'000'000, 1)));
    Expected<std::shared_ptr<SurveyState>> created =
        SurveyState::create(SurveyState::Identity{last_id_, join.building, join.owner}, join.camera, join.mount,
                            environment_);
    if (!created) return refuse(v1::RESULT_CODE_INVALID_CAMERA, "Hello: " + created.error().message);
    it = surveys_.emplace(join.building, std::move(*created)).first;
    publish_size();
  }
  const std::shared_ptr<SurveyState>& survey = it->second;
  if (!(survey->owner() == join.owner)) {
    const std::string who = survey->robot_id() == join.owner.robot_id()
                                ? "robot '" + survey->robot_id() + "' with another credential"
                                : "robot '" + join.owner.robot_id() + "'";
    return refuse(v1::RESULT_CODE_PERMISSION_DENIED,
                  "the survey of '" + join.building + "' belongs to robot '" + survey->robot_id() +
                      "' and the credential it started with; " + who +
                      " may not feed it (one owner surveys a building at a time: finish or discard that survey first)");
  }
  if (!survey->same_rig(join.camera, join.mount)) {
    return refuse(v1::RESULT_CODE_INVALID_CAMERA, "robot '" + join.owner.robot_id() + "' started the survey of '" +
                                                      join.building +
                                                      "' with another camera or mount; finish it first");
  }
  survey->attach(join.session_id);
  return survey;
}

bool SurveyRegistry::adopt(std::shared_ptr<SurveyState> survey) {
  std::lock_guard lock(mutex_);
  if (surveys_.size() >= kMaxSurveys || surveys_.contains(survey->building())) return false;
  last_id_ = std::max(last_id_, survey->survey_id());
  surveys_.emplace(survey->building(), std::move(survey));
  publish_size();
  return true;
}

void SurveyRegistry::ids_after(std::uint64_t survey_id) {
  std::lock_guard lock(mutex_);
  last_id_ = std::max(last_id_, survey_id);
}

std::shared_ptr<SurveyState> SurveyRegistry::find(const std::string& building) const {
  std::lock_guard lock(mutex_);
  auto it = surveys_.find(building);
  return it == surveys_.end() ? nullptr : it->second;
}

void SurveyRegistry::end(const std::shared_ptr<SurveyState>& survey, SurveyState::Ending why) {
  {
    std::lock_guard lock(mutex_);
    auto it = surveys_.find(survey->building());
    if (it != surveys_.end() && it->second == survey) {
      surveys_.erase(it);
      ended_ids_.push_back(survey->survey_id());
    }
    publish_size();
  }
  survey->end(why);
}

std::vector<std::shared_ptr<SurveyState>> SurveyRegistry::expire_idle(std::int64_t now_unix_ns, std::int64_t idle_ns) {
  std::vector<std::shared_ptr<SurveyState>> idle;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [building, survey] : surveys_) {
      if (now_unix_ns - survey->last_input_unix_ns() >= idle_ns) idle.push_back(survey);
    }
  }
  for (const auto& survey : idle) end(survey, SurveyState::Ending::kExpired);
  return idle;
}

SurveyCheckpointWork SurveyRegistry::checkpoint_work() {
  std::lock_guard lock(mutex_);
  SurveyCheckpointWork work;
  work.surveys.reserve(surveys_.size());
  for (const auto& [building, survey] : surveys_) work.surveys.push_back(survey);
  work.ended_ids.swap(ended_ids_);
  return work;
}

void SurveyRegistry::requeue_ended(const std::vector<std::uint64_t>& ids) {
  std::lock_guard lock(mutex_);
  ended_ids_.insert(ended_ids_.end(), ids.begin(), ids.end());
}

void SurveyRegistry::publish_size() {
  if (open_gauge_) open_gauge_->store(surveys_.size(), std::memory_order_relaxed);
}

std::size_t SurveyRegistry::size() const {
  std::lock_guard lock(mutex_);
  return surveys_.size();
}

}  // namespace vlp::server
