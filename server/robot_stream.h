#pragma once
// What positioning and survey sessions share: the checks a robot's streams
// pass whatever the mode (sensor_checks.h), and the frames it has sent, for
// the admin listing.
//
// Thread safety: accept_frame() on the session's strand; frames_received()
// from any thread.

#include <atomic>
#include <cstdint>

#include "server/metrics.h"
#include "server/sensor_checks.h"
#include "server/session_handler.h"

namespace vlp::server {

class RobotStream {
 public:
  RobotStream(const CameraModel& camera, const SessionLimits& limits, Metrics& metrics)
      : checks_(camera, limits), metrics_(metrics) {}

  // Counts a Frame and checks it; false: refused (answered through `link`).
  bool accept_frame(const v1::Frame& frame, SessionLink& link);
  SensorStreamChecks& checks() { return checks_; }
  std::uint64_t frames_received() const { return frames_received_.load(std::memory_order_relaxed); }

 private:
  SensorStreamChecks checks_;
  Metrics& metrics_;
  std::atomic<std::uint64_t> frames_received_{0};
};

}  // namespace vlp::server
