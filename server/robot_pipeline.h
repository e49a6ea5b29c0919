#pragma once
// One robot's positioning on the worker pool: its frames' crops are decoded
// there (PNG / zstd, then decode_lights) and handed to its RobotLocalizer,
// the positioning path vlp-replay runs too, which is touched only from one
// strand of the pool, so it sees its inputs in order while different robots
// run in parallel. The I/O thread only converts (server/wire_inputs.h) and
// submits; answers leave as values through an AnswerSink.
//
// Frames in flight: frames received but not yet started wait in a
// DropOldestQueue of max_frames_in_flight; when it is full the oldest is
// dropped, counted and reported to the robot (Error FRAME_DROPPED with its
// frame_id). Yaw and odometry wait in a queue of their own, bounded by
// kMaxQueuedSensorSamples (beyond it a sample is dropped and counted: a
// pipeline that far behind is overloaded and fresh samples matter more).
// One drain on the strand takes both in arrival order (every input carries
// a sequence number), so the localizer sees exactly what the robot sent, in
// order, and a read that brought a frame and the samples riding with it
// costs one hand-over to the pool, not one per message.
//
// Frames whose yaw has not arrived wait inside the localizer; an expiry
// timer on the strand answers them once SyncConfig::max_wait_ns has run out
// in the robot's clock (estimated from the newest robot time stamp and when
// it arrived). That wait only decides frames whose yaw stream stopped; every
// other answer is fixed by the samples themselves (robot_localizer.h).
//
// Thread safety: submit_*, finish and the counters are safe from any thread;
// everything else runs on the strand.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>

#include "core/robot_localizer.h"
#include "core/stripe_decoder.h"
#include "server/drop_oldest_queue.h"
#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/pipeline_answers.h"
#include "server/robot_inputs.h"
#include "server/server_config.h"

namespace vlp::server {

inline constexpr std::uint32_t kMaxQueuedSensorSamples = 1024;
// The robot's session stops reading its socket while this many samples
// wait, and reads on once they are down to the resume mark (checked every
// kSampleBacklogPoll): bursts are absorbed by TCP instead of dropped.
inline constexpr std::uint32_t kPauseReadingAtQueuedSamples = kMaxQueuedSensorSamples / 2;
inline constexpr std::uint32_t kResumeReadingAtQueuedSamples = kMaxQueuedSensorSamples / 8;
inline constexpr std::chrono::milliseconds kSampleBacklogPoll{1};

class RobotPipeline : public std::enable_shared_from_this<RobotPipeline> {
 public:
  using Clock = std::chrono::steady_clock;
  using Executor = boost::asio::thread_pool::executor_type;

  struct Settings {
    LocalizerConfig localizer;  // with the hint (ServerConfig::hint_radius_mm, hint_max_age_ms)
    StripeDecoderConfig decoder;
    SessionLimits limits;
    std::string robot_id;  // for logs
  };

  static Expected<std::shared_ptr<RobotPipeline>> create(Executor executor, Settings settings,
                                                         std::shared_ptr<BuildingMapSlot> map_slot,
                                                         std::shared_ptr<AnswerSink> answers, Metrics& metrics);

  // The frame has passed SensorStreamChecks. May drop the oldest queued frame.
  void submit_frame(EncodedFrame frame, Clock::time_point received);
  void submit_yaw(const YawSample& yaw, Clock::time_point received);
  void submit_odometry(const OdomSample& odometry, Clock::time_point received);

  // Stops taking input, answers every queued frame and every frame waiting
  // for yaw (the wait is cut short), then calls done on the pool.
  void finish(std::function<void()> done);

  // Samples submitted and not yet given to the localizer.
  std::size_t queued_samples();
  // Frames submitted and not answered yet (queued, running or waiting for yaw).
  std::uint64_t unanswered_frames() const { return unanswered_.load(std::memory_order_relaxed); }
  std::uint64_t frames_dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t positions_sent() const { return positions_.load(std::memory_order_relaxed); }
  std::uint64_t map_version() const { return map_version_.load(std::memory_order_relaxed); }
  // The localizer's self-calibration as of its last answer (any thread).
  struct Calibration {
    MountCorrection mount;
    std::optional<double> yaw_bias_rad;
  };
  Calibration calibration() const;

 private:
  struct QueuedFrame {
    EncodedFrame frame;
    Clock::time_point received;
    std::uint64_t sequence = 0;  // arrival order among frames and samples
  };
  struct QueuedSample {
    std::variant<YawSample, OdomSample> sample;
    Clock::time_point received;
    std::uint64_t sequence = 0;
  };
  // A frame inside the localizer, waiting for its output.
  struct WaitingFrame {
    FrameKey key = 0;
    std::uint64_t frame_id = 0;
    Clock::time_point received;
  };

  RobotPipeline(Executor executor, Settings settings, RobotLocalizer localizer,
                std::shared_ptr<BuildingMapSlot> map_slot, std::shared_ptr<AnswerSink> answers, Metrics& metrics);

  // Appends a sample; false when kMaxQueuedSensorSamples are waiting.
  bool queue_sample(QueuedSample sample);
  using QueuedInput = std::variant<QueuedFrame, QueuedSample>;
  // The oldest queued input, frame or sample; empty when both queues are.
  std::optional<QueuedInput> pop_next();  // under queue_mutex_
  void drain();  // strand
  void process(QueuedInput input);  // strand
  void process(QueuedFrame queued);  // strand
  void process(const QueuedSample& queued);  // strand
  void refresh_map();  // strand
  void emit(std::vector<LocalizerOutput> outputs);  // strand
  void expire_now();  // strand
  void arm_expiry();  // strand
  void note_robot_time(TimeNs t_ns, Clock::time_point received);  // strand
  TimeNs robot_now() const;  // strand
  void refuse(const InputRefusal& refusal);

  boost::asio::strand<Executor> strand_;
  Settings settings_;
  RobotLocalizer localizer_;  // strand only
  std::shared_ptr<BuildingMapSlot> map_slot_;
  std::shared_ptr<AnswerSink> answers_;
  Metrics& metrics_;

  std::mutex queue_mutex_;  // guards queue_, samples_, next_sequence_, drain_scheduled_, finishing_
  DropOldestQueue<QueuedFrame> queue_;
  std::deque<QueuedSample> samples_;
  std::uint64_t next_sequence_ = 0;
  bool drain_scheduled_ = false;
  bool finishing_ = false;

  // Strand only.
  std::deque<WaitingFrame> waiting_;
  std::uint64_t applied_map_version_ = 0;
  bool have_map_ = false;
  std::optional<TimeNs> newest_robot_t_ns_;
  Clock::time_point newest_robot_t_received_;
  boost::asio::steady_timer expiry_timer_;
  bool expiry_armed_ = false;

  std::atomic<std::uint64_t> unanswered_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> positions_{0};
  std::atomic<std::uint64_t> map_version_{0};
  mutable std::mutex calibration_mutex_;  // guards calibration_
  Calibration calibration_;
};

}  // namespace vlp::server
