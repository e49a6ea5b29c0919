#pragma once
// What waits to be written to the server, in two bounded lanes: sensor
// samples (yaw, odometry, SLAM poses) and frames. Samples go first: they are
// small, and the server needs the yaw around a frame's exposure to use the
// frame at all. Each lane drops its oldest entry when full, so a stalled
// server or a long outage costs memory bounded by the lane sizes and the
// newest data is what arrives. Thread-safe: the caller's and the frame
// thread push, the network thread pops.

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>

#include "core/drop_oldest_queue.h"
#include "sdk/src/wire_messages.h"

namespace vlp::sdk::internal {

enum class OutboxLane { kSamples, kFrames };

struct OutgoingMessage {
  OutboxLane lane = OutboxLane::kSamples;
  proto::MessageType type = proto::MessageType::kYaw;
  WireBytes bytes;
  std::uint32_t crops = 0;  // frames: how many crops it carries
  std::int64_t t_ns = 0;    // the frame's or sample's time stamp
  // Frames: when the lowest row of its crops was exposed. The server
  // matches yaw at each light's exposure, so this is the stamp the frame
  // needs a sample after.
  std::int64_t lights_exposed_by_ns = 0;
  std::uint64_t frame_id = 0;  // frames: the id its answer will name
  std::chrono::steady_clock::time_point queued_at{};  // set by Outbox::push
};

// What the writer needs to decide whether to write now.
struct OutboxState {
  std::size_t samples = 0;
  std::size_t frames = 0;
  std::chrono::steady_clock::time_point oldest_sample_queued_at{};  // when samples > 0
  std::int64_t newest_sample_t_ns = 0;                               // when samples > 0
};

struct OutboxCounts {
  std::uint64_t samples_dropped = 0;
  std::uint64_t frames_dropped = 0;
  std::uint32_t frames_queued = 0;
  std::uint32_t samples_queued = 0;
};

class Outbox {
 public:
  Outbox(std::size_t max_samples, std::size_t max_frames) : samples_(max_samples), frames_(max_frames) {}

  // Returns true when the message's lane was empty before (the writer may be
  // idle, or holding samples for a frame, and needs waking).
  bool push(OutgoingMessage message);
  std::optional<OutgoingMessage> pop();
  OutboxState state() const;
  void clear_frames();
  OutboxCounts counts() const;

 private:
  mutable std::mutex mutex_;
  DropOldestQueue<OutgoingMessage> samples_;
  DropOldestQueue<OutgoingMessage> frames_;
};

}  // namespace vlp::sdk::internal
