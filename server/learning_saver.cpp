#include "server/learning_saver.h"

namespace vlp::server {

void LearningSaver::offer(const std::string& building, const std::string& robot_id, const RobotLearning& learning) {
  std::lock_guard lock(mutex_);
  auto key = std::make_pair(building, robot_id);
  auto it = pending_.find(key);
  if (it != pending_.end()) {
    it->second = learning;
    return;
  }
  if (pending_.size() >= kMaxPendingLearnings) return;
  pending_.emplace(std::move(key), learning);
}

std::vector<LearningRecord> LearningSaver::take() {
  std::map<std::pair<std::string, std::string>, RobotLearning> taken;
  {
    std::lock_guard lock(mutex_);
    taken.swap(pending_);
  }
  std::vector<LearningRecord> out;
  out.reserve(taken.size());
  for (auto& [key, learning] : taken) out.push_back(LearningRecord{key.first, key.second, std::move(learning)});
  return out;
}

}  // namespace vlp::server
