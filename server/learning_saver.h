#pragma once
// Robots' learnings (core/robot_localizer.h RobotLearning) on their way to
// the store: each robot's pipeline offers its newest one as it learns (cheap,
// from its strand), and the server writes what was offered every
// kLearningFlushInterval in one store transaction, so 300 learning robots
// cost one small commit a second rather than one each. A server killed
// mid-session loses at most one interval of what its robots learnt.
//
// Thread safety: offer() and take() may be called from any thread.

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/robot_localizer.h"

namespace vlp::server {

inline constexpr std::chrono::seconds kLearningFlushInterval{1};
// Robots whose learning waits for the next flush; beyond it the offer is
// dropped (the robot offers again as it learns on).
inline constexpr std::size_t kMaxPendingLearnings = 100'000;

struct LearningRecord {
  std::string building;
  std::string robot_id;
  RobotLearning learning;
};

class LearningSaver {
 public:
  // The robot's newest learning replaces any it offered since the last take.
  void offer(const std::string& building, const std::string& robot_id, const RobotLearning& learning);
  // Everything offered since the last take, one record per robot, by name.
  std::vector<LearningRecord> take();

 private:
  std::mutex mutex_;
  std::map<std::pair<std::string, std::string>, RobotLearning> pending_;
};

}  // namespace vlp::server
