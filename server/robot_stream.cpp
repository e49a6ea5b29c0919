#include "server/robot_stream.h"

#include <spdlog/spdlog.h>

namespace vlp::server {

bool RobotStream::accept_frame(const v1::Frame& frame, SessionLink& link) {
  frames_received_.fetch_add(1, std::memory_order_relaxed);
  metrics_.frames_received.fetch_add(1, std::memory_order_relaxed);
  if (std::optional<Refusal> refusal = checks_.check_frame(frame)) {
    metrics_.frames_refused.fetch_add(1, std::memory_order_relaxed);
    spdlog::debug("{} frame {} refused: {}", link.tag(), frame.frame_id(), refusal->message);
    link.send_refusal(*refusal);
    return false;
  }
  return true;
}

}  // namespace vlp::server
