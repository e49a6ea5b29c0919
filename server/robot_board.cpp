#include "server/robot_board.h"

#include <limits>

namespace vlp::server {

RobotTrack::RobotTrack(std::string building, std::string robot_id, std::uint64_t session_id,
                       std::int64_t connected_unix_ns, std::optional<LatestPosition> previous) {
  state_.building = std::move(building);
  state_.robot_id = std::move(robot_id);
  state_.session_id = session_id;
  state_.session_open = true;
  state_.connected_unix_ns = connected_unix_ns;
  state_.latest = std::move(previous);
}

void RobotTrack::position(TimeNs t_ns, const Fix& fix, std::uint64_t map_version, std::int64_t answered_unix_ns) {
  std::lock_guard lock(mutex_);
  if (fix.source == FixSource::kVlp) {
    ++state_.counts.vlp_fixes;
  } else {
    ++state_.counts.odometry_fixes;
  }
  if (!state_.latest) state_.latest.emplace();
  LatestPosition& latest = *state_.latest;
  latest.t_ns = t_ns;
  latest.fix.pose = fix.pose;
  latest.fix.covariance = fix.covariance;
  latest.fix.source = fix.source;
  latest.fix.led_ids.assign(fix.led_ids.begin(), fix.led_ids.end());  // reuses the vector's memory
  latest.fix.sync_gap_ns = fix.sync_gap_ns;
  latest.fix.yaw_estimated = fix.yaw_estimated;
  latest.map_version = map_version;
  latest.answered_unix_ns = answered_unix_ns;
}

void RobotTrack::no_fix() {
  std::lock_guard lock(mutex_);
  ++state_.counts.no_fixes;
}

void RobotTrack::close() {
  std::lock_guard lock(mutex_);
  state_.session_open = false;
}

RobotSnapshot RobotTrack::snapshot() const {
  std::lock_guard lock(mutex_);
  return state_;
}

std::int64_t RobotTrack::last_activity_unix_ns() const {
  std::lock_guard lock(mutex_);
  return state_.latest ? state_.latest->answered_unix_ns : state_.connected_unix_ns;
}

bool RobotTrack::open() const {
  std::lock_guard lock(mutex_);
  return state_.session_open;
}

std::shared_ptr<RobotTrack> RobotBoard::open(const std::string& building, const std::string& robot_id,
                                             std::uint64_t session_id, std::int64_t connected_unix_ns) {
  std::lock_guard lock(mutex_);
  std::shared_ptr<RobotTrack>& slot = tracks_[Key{building, robot_id}];
  std::optional<LatestPosition> previous;
  if (slot) {
    previous = slot->snapshot().latest;
    if (!slot->open()) --closed_;
  }
  slot = std::make_shared<RobotTrack>(building, robot_id, session_id, connected_unix_ns, std::move(previous));
  return slot;
}

void RobotBoard::close(const std::shared_ptr<RobotTrack>& track) {
  if (!track) return;
  std::lock_guard lock(mutex_);
  const RobotSnapshot s = track->snapshot();
  track->close();
  const auto it = tracks_.find(Key{s.building, s.robot_id});
  // A newer session of the robot replaced this track: it is no longer kept.
  if (it == tracks_.end() || it->second != track || !s.session_open) return;
  ++closed_;
  if (closed_ > kMaxRememberedRobots) forget_oldest_closed();
}

void RobotBoard::forget_oldest_closed() {
  auto oldest = tracks_.end();
  std::int64_t oldest_ns = std::numeric_limits<std::int64_t>::max();
  for (auto it = tracks_.begin(); it != tracks_.end(); ++it) {
    if (it->second->open()) continue;
    const std::int64_t t = it->second->last_activity_unix_ns();
    if (t < oldest_ns) {
      oldest_ns = t;
      oldest = it;
    }
  }
  if (oldest == tracks_.end()) return;
  tracks_.erase(oldest);
  --closed_;
}

std::vector<RobotSnapshot> RobotBoard::building(const std::string& building) const {
  std::vector<RobotSnapshot> out;
  std::lock_guard lock(mutex_);
  // Keys sort by building, then robot id: one contiguous range.
  for (auto it = tracks_.lower_bound(Key{building, std::string()}); it != tracks_.end() && it->first.first == building;
       ++it) {
    out.push_back(it->second->snapshot());
  }
  return out;
}

std::vector<RobotSnapshot> RobotBoard::all() const {
  std::vector<RobotSnapshot> out;
  std::lock_guard lock(mutex_);
  out.reserve(tracks_.size());
  for (const auto& [key, track] : tracks_) out.push_back(track->snapshot());
  return out;
}

std::size_t RobotBoard::size() const {
  std::lock_guard lock(mutex_);
  return tracks_.size();
}

}  // namespace vlp::server
