#pragma once
// The latest answer of every positioning robot, for the HTTP API's reads
// (http_api.h): each robot's last position (pose, covariance, source, LED
// ids, stamps) and its session's answer counts. Fed where answers are sent
// (wire_answers.h), read by the HTTP thread, so that an HTTP request never
// touches a session, a pipeline or the I/O thread.
//
// One RobotTrack per positioning session, handed to its WireAnswers; the
// board keeps the newest track of each (building, robot id). A track whose
// session ended stays readable (session_open false) so that the API still
// shows where a robot was last seen, up to kMaxRememberedRobots ended ones
// (beyond it the one answered longest ago is forgotten). A new session of
// the same robot starts from its previous latest position, with counts at 0.
//
// Thread safety: all members of both classes are safe to call concurrently.
// A track's writer (its pipeline's strand) takes only the track's own mutex.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/robot_localizer.h"

namespace vlp::server {

// Robots whose sessions ended that the board still answers for.
inline constexpr std::size_t kMaxRememberedRobots = 10000;

struct RobotAnswerCounts {
  std::uint64_t vlp_fixes = 0;       // positions solved from LEDs
  std::uint64_t odometry_fixes = 0;  // positions carried forward by odometry
  std::uint64_t no_fixes = 0;
  std::uint64_t answered() const { return vlp_fixes + odometry_fixes + no_fixes; }
};

struct LatestPosition {
  TimeNs t_ns = 0;  // the frame's capture stamp, the robot's clock
  Fix fix;          // base_link in the building's map frame
  std::uint64_t map_version = 0;
  std::int64_t answered_unix_ns = 0;  // the server's clock when the answer was sent
};

struct RobotSnapshot {
  std::string building;
  std::string robot_id;
  std::uint64_t session_id = 0;
  bool session_open = false;
  std::int64_t connected_unix_ns = 0;
  RobotAnswerCounts counts;  // this session's
  std::optional<LatestPosition> latest;
};

class RobotTrack {
 public:
  RobotTrack(std::string building, std::string robot_id, std::uint64_t session_id, std::int64_t connected_unix_ns,
             std::optional<LatestPosition> previous);

  void position(TimeNs t_ns, const Fix& fix, std::uint64_t map_version, std::int64_t answered_unix_ns);
  void no_fix();
  void close();
  RobotSnapshot snapshot() const;
  // For the board's eviction: when the robot was last answered (or connected).
  std::int64_t last_activity_unix_ns() const;
  bool open() const;

 private:
  mutable std::mutex mutex_;
  RobotSnapshot state_;  // guarded by mutex_
};

class RobotBoard {
 public:
  // A positioning session began: its track, now the robot's newest.
  std::shared_ptr<RobotTrack> open(const std::string& building, const std::string& robot_id,
                                   std::uint64_t session_id, std::int64_t connected_unix_ns);
  // Its session ended: the track stays readable, marked closed.
  void close(const std::shared_ptr<RobotTrack>& track);

  // Every robot of a building (newest track each), sorted by robot id.
  std::vector<RobotSnapshot> building(const std::string& building) const;
  // Every robot of every building.
  std::vector<RobotSnapshot> all() const;
  std::size_t size() const;

 private:
  using Key = std::pair<std::string, std::string>;  // building, robot id
  void forget_oldest_closed();  // under mutex_

  mutable std::mutex mutex_;
  std::map<Key, std::shared_ptr<RobotTrack>> tracks_;  // guarded by mutex_
  std::size_t closed_ = 0;                             // guarded by mutex_: tracks closed through close()
};

}  // namespace vlp::server
