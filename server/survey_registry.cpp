#include "server/survey_registry.h"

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
    Expected<std::shared_ptr<SurveyState>> created =
        SurveyState::create(join.building, join.robot_id, join.camera, join.mount);
    if (!created) return refuse(v1::RESULT_CODE_INVALID_CAMERA, "Hello: " + created.error().message);
    it = surveys_.emplace(join.building, std::move(*created)).first;
    publish_size();
  }
  const std::shared_ptr<SurveyState>& survey = it->second;
  if (survey->robot_id() != join.robot_id) {
    return refuse(v1::RESULT_CODE_INVALID_VALUE,
                  "the survey of '" + join.building + "' is fed by robot '" + survey->robot_id() +
                      "'; one robot surveys a building at a time (finish that survey first)");
  }
  if (!survey->same_rig(join.camera, join.mount)) {
    return refuse(v1::RESULT_CODE_INVALID_CAMERA, "robot '" + join.robot_id + "' started the survey of '" +
                                                      join.building +
                                                      "' with another camera or mount; finish it first");
  }
  survey->attach(join.session_id);
  return survey;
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
    if (it != surveys_.end() && it->second == survey) surveys_.erase(it);
    publish_size();
  }
  survey->end(why);
}

void SurveyRegistry::publish_size() {
  if (open_gauge_) open_gauge_->store(surveys_.size(), std::memory_order_relaxed);
}

std::size_t SurveyRegistry::size() const {
  std::lock_guard lock(mutex_);
  return surveys_.size();
}

}  // namespace vlp::server
