#pragma once
// Positioning that outlives a connection. A robot's Wi-Fi drops, or it
// roams to another access point, and its SDK reconnects within a second or
// two, resending what was unanswered (docs/sdk.md). Starting a new pipeline
// then would lose the last fix's hint, the odometry carried since, and
// what the yaw filter and the self-calibration learnt since the last store
// write, and the answers would differ from an unbroken session's. So a
// positioning session that ends without a goodbye parks its pipeline here
// under the robot's building, robot id and SDK instance (Hello.resume_token,
// random per SDK Client), and that robot's next session continues it:
//
//   - the same instance reconnects within kResumeWindow: it continues the
//     parked pipeline (if its camera, mount, sync policy and floor are the
//     same; robot_pipeline.h);
//   - the same instance says Hello while its old session still looks alive
//     (the server has not yet seen the dead connection): the old session is
//     closed (Error SESSION_REPLACED) and the new one continues its pipeline;
//   - anything else (another instance, a rebooted robot, other settings,
//     Hello.learning FRESH) starts a pipeline of its own. Another instance's
//     parked pipelines of the same robot id are finished then (that robot
//     restarted), and the new one starts from what they learnt, which may
//     be newer than the store's.
//
// Parking offers what the pipeline learnt to the store at once (after the
// inputs it has queued), so nothing learnt waits on a robot that never
// comes back. A parked pipeline not taken within kResumeWindow is finished
// by expire(); at shutdown, all are.
//
// Thread safety: all members are safe to call concurrently.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace vlp::server {

class RobotPipeline;

inline constexpr std::chrono::seconds kResumeWindow{30};

struct RobotKey {
  std::string building;
  std::string robot_id;
  std::string credential;    // the stored credential's key id; empty: a configured token
  std::string resume_token;  // the SDK instance; empty: never continued
  friend bool operator<(const RobotKey& a, const RobotKey& b) {
    return std::tie(a.building, a.robot_id, a.credential, a.resume_token) <
           std::tie(b.building, b.robot_id, b.credential, b.resume_token);
  }
};

class RobotContinuity {
 public:
  using Clock = std::chrono::steady_clock;

  // parked_gauge (may be null) is kept at the number of parked pipelines.
  explicit RobotContinuity(std::atomic<std::uint64_t>* parked_gauge = nullptr) : parked_gauge_(parked_gauge) {}

  // A positioning session's pipeline, live: `release` (called at most once,
  // without the lock) asks that session to let go of it and close.
  void live(const RobotKey& key, std::uint64_t session_id, std::shared_ptr<RobotPipeline> pipeline,
            std::function<void()> release);
  // The session ended without finishing its pipeline: detach it and keep it
  // for the robot's next session; false (nothing done) if this session's
  // pipeline is not here (taken by the robot's new connection, or no token).
  bool park(const RobotKey& key, std::uint64_t session_id, Clock::time_point now);
  // The session finished its pipeline itself (graceful close): forget it.
  void forget(const RobotKey& key, std::uint64_t session_id);
  struct Taken {
    // The robot's pipeline, parked or live (then its session is released),
    // for the new session to continue or to finish.
    std::shared_ptr<RobotPipeline> same;
    // Parked pipelines of the building and robot id under other resume
    // tokens (with supersede_others), for the caller to finish.
    std::vector<std::shared_ptr<RobotPipeline>> superseded;
  };
  Taken take(const RobotKey& key, bool supersede_others);
  // Pipelines parked longer than `window`, removed, for the caller to finish.
  std::vector<std::shared_ptr<RobotPipeline>> expire(Clock::time_point now, Clock::duration window);
  // Every parked pipeline, removed (shutdown).
  std::vector<std::shared_ptr<RobotPipeline>> take_parked();

 private:
  struct Entry {
    std::uint64_t session_id = 0;
    std::shared_ptr<RobotPipeline> pipeline;
    std::function<void()> release;          // while live
    std::optional<Clock::time_point> parked_at;  // once parked
  };
  void count_parked();  // under mutex_

  std::atomic<std::uint64_t>* parked_gauge_;
  std::mutex mutex_;
  std::map<RobotKey, Entry> entries_;
};

}  // namespace vlp::server
