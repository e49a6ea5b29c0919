#pragma once
// A session's frames received and not yet started, for a pipeline that
// works through them on a strand of the worker pool: at most
// max_frames_in_flight wait; a new one past that evicts the oldest (its
// pose is the most out of date), which the pipeline reports as
// dropped (pipeline_answers.h frame_dropped). Also tracks whether a drain of the queue is scheduled, so
// a burst of frames posts one drain, and stops taking frames at shutdown.
//
// Thread safety: all members are safe to call concurrently (one mutex).

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "core/drop_oldest_queue.h"
#include "server/robot_inputs.h"

namespace vlp::server {

struct QueuedFrame {
  EncodedFrame frame;
  std::chrono::steady_clock::time_point received;
};

class FramesInFlight {
 public:
  explicit FramesInFlight(std::size_t max_frames) : queue_(max_frames) {}

  struct Pushed {
    bool accepted = false;                // false once stop() was called
    bool schedule_drain = false;          // the caller posts a drain
    std::optional<QueuedFrame> evicted;   // the oldest, dropped to make room
  };
  Pushed push(QueuedFrame frame);
  // For the drain: the next frame, or nullopt, which ends the drain (the
  // next push schedules a new one).
  std::optional<QueuedFrame> next_for_drain();
  // For shutdown: the next frame left, whatever the drain state.
  std::optional<QueuedFrame> pop();
  // No more frames are taken.
  void stop();

  std::size_t capacity() const { return queue_.capacity(); }

 private:
  std::mutex mutex_;
  DropOldestQueue<QueuedFrame> queue_;
  bool drain_scheduled_ = false;
  bool stopped_ = false;
};

}  // namespace vlp::server
