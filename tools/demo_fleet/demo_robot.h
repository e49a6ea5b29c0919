#pragma once
// One simulated robot of the demo: streams the shared demo recording
// through the SDK at its real rate (from its own starting point, looping
// with continuing time stamps), and scores each position the server returns
// against the recording's truth.
//
// Thread safety: start/stop from one thread; snapshot() and summary() from
// any. The stream runs on the robot's own thread; positions arrive on the
// SDK's network thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <vlp/client.h>

#include "evaluation/truth_track.h"
#include "tools/demo_fleet/demo_recording.h"

namespace vlp::demo {

// Frames awaiting their answer whose recording time we remember; older
// ones are forgotten (their answer, if it ever comes, is not scored).
inline constexpr std::size_t kMaxUnansweredFrames = 4096;
// Errors kept for the summary (an hour at 30 Hz).
inline constexpr std::size_t kMaxScoredPositions = 108'000;

struct DemoRobotOptions {
  std::string robot_id;
  std::string server;  // host:port
  std::string credentials;
  sdk::TlsOptions tls;  // the server's CA, or plaintext
  double start_fraction = 0.0;  // where in the recording this robot starts, 0..1
};

struct RobotSnapshot {
  std::string robot_id;
  sdk::ConnectionState state = sdk::ConnectionState::kDisconnected;
  std::string state_message;
  double t_s = 0.0;  // robot time since its start
  std::optional<sdk::Position> last;
  std::optional<double> last_error_m;
  std::uint64_t positions = 0;
  std::uint64_t frames_sent = 0;
};

struct RobotSummary {
  std::string robot_id;
  std::uint64_t frames = 0;     // submitted
  std::uint64_t positions = 0;  // all sources
  std::uint64_t vlp_fixes = 0;
  std::uint64_t dropped = 0;    // on board and by the server
  std::vector<double> errors_m; // every scored position
};

class DemoRobot {
 public:
  DemoRobot(std::shared_ptr<const DemoRecording> recording, DemoRobotOptions options);
  ~DemoRobot();

  // Starts the SDK client and the stream; false with `message` if the SDK refused.
  bool start(std::string* message);
  void stop();

  RobotSnapshot snapshot() const;
  RobotSummary summary() const;

 private:
  void stream();
  void on_position(const sdk::Position& position);

  const std::shared_ptr<const DemoRecording> recording_;
  const DemoRobotOptions options_;
  const evaluation::TruthTrack truth_;
  std::unique_ptr<sdk::Client> client_;
  sdk::Subscription position_sub_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::int64_t> robot_elapsed_ns_{0};
  std::thread thread_;

  mutable std::mutex mutex_;
  std::map<std::uint64_t, TimeNs> unanswered_;  // frame id -> recording time of the frame
  std::optional<sdk::Position> last_;
  std::optional<double> last_error_m_;
  std::uint64_t positions_ = 0;
  std::uint64_t vlp_fixes_ = 0;
  std::vector<double> errors_m_;
};

}  // namespace vlp::demo
