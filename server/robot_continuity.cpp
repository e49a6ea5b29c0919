#include "server/robot_continuity.h"

#include <utility>

#include "server/robot_pipeline.h"

namespace vlp::server {

void RobotContinuity::live(const RobotKey& key, std::uint64_t session_id, std::shared_ptr<RobotPipeline> pipeline,
                           std::function<void()> release) {
  if (key.resume_token.empty()) return;
  std::lock_guard lock(mutex_);
  entries_[key] = Entry{session_id, std::move(pipeline), std::move(release), std::nullopt};
}

bool RobotContinuity::park(const RobotKey& key, std::uint64_t session_id, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(key);
  if (it == entries_.end() || it->second.session_id != session_id) return false;
  // Under the lock: a take() (and the new session's attach) comes after.
  it->second.pipeline->detach();
  it->second.release = nullptr;
  it->second.parked_at = now;
  count_parked();
  return true;
}

void RobotContinuity::forget(const RobotKey& key, std::uint64_t session_id) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(key);
  if (it != entries_.end() && it->second.session_id == session_id) entries_.erase(it);
}

RobotContinuity::Taken RobotContinuity::take(const RobotKey& key, bool supersede_others) {
  Taken taken;
  std::function<void()> release;
  {
    std::lock_guard lock(mutex_);
    auto it = entries_.lower_bound(RobotKey{key.building, key.robot_id, key.credential, ""});
    while (it != entries_.end() && it->first.building == key.building && it->first.robot_id == key.robot_id &&
           it->first.credential == key.credential) {
      if (!key.resume_token.empty() && it->first.resume_token == key.resume_token) {
        taken.same = std::move(it->second.pipeline);
        release = std::move(it->second.release);
      } else if (supersede_others && it->second.parked_at) {
        taken.superseded.push_back(std::move(it->second.pipeline));
      } else {
        ++it;  // another instance's live session: not this one's business
        continue;
      }
      it = entries_.erase(it);
    }
    count_parked();
  }
  if (release) release();
  return taken;
}

std::vector<std::shared_ptr<RobotPipeline>> RobotContinuity::expire(Clock::time_point now, Clock::duration window) {
  std::vector<std::shared_ptr<RobotPipeline>> expired;
  std::lock_guard lock(mutex_);
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (it->second.parked_at && now - *it->second.parked_at >= window) {
      expired.push_back(std::move(it->second.pipeline));
      it = entries_.erase(it);
    } else {
      ++it;
    }
  }
  count_parked();
  return expired;
}

std::vector<std::shared_ptr<RobotPipeline>> RobotContinuity::take_parked() {
  return expire(Clock::time_point::max(), Clock::duration::zero());
}

void RobotContinuity::count_parked() {
  if (!parked_gauge_) return;
  std::uint64_t n = 0;
  for (const auto& [key, entry] : entries_) n += entry.parked_at.has_value();
  parked_gauge_->store(n, std::memory_order_relaxed);
}

}  // namespace vlp::server
