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
// A robot's connection may end while its pipeline lives on (server/
// robot_continuity.h): detach() parks it (answers go nowhere, robot time
// stands still, so no waiting frame expires for want of samples that are
// on their way again), attach() gives it to the robot's next session.
// Inputs carry the generation of the session that sent them: a stale
// session's late inputs are ignored, and what the SDK resends after its
// reconnect (recent samples, unanswered frames; docs/sdk.md) is recognised
// as a duplicate: a sample no newer than the last of the previous
// generation is skipped, a frame still waiting is left to its answer, and a
// frame answered already gets that answer again. So a reconnect costs no
// answer: they are those of one unbroken session.
//
// Thread safety: submit_*, attach, detach, finish and the counters are safe
// from any thread; everything else runs on the strand.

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
#include "core/drop_oldest_queue.h"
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
// How often a learning robot's self-calibration is offered for storing (the
// saver writes every kLearningFlushInterval).
inline constexpr std::chrono::milliseconds kLearningOfferInterval{250};
// Answers kept for frames the robot may resend after a reconnect: as many
// as the SDK resends (sdk/src/network_link.cpp kMaxResentFrames).
inline constexpr std::size_t kMaxRecentAnswers = 64;

class RobotPipeline : public std::enable_shared_from_this<RobotPipeline> {
 public:
  using Clock = std::chrono::steady_clock;
  using Executor = boost::asio::thread_pool::executor_type;

  struct Settings {
    LocalizerConfig localizer;  // with the hint (ServerConfig::hint_radius_mm, hint_max_age_ms)
    StripeDecoderConfig decoder;
    SessionLimits limits;
    std::string robot_id;  // for logs
    // What an earlier session of this robot learnt (the store's), to go on from.
    std::optional<RobotLearning> learning;
    // Called on the strand with what the localizer has learnt, at most every
    // kLearningOfferInterval while it learns and once when the pipeline
    // finishes; it must not block (the session offers it to LearningSaver).
    std::function<void(const RobotLearning&)> save_learning;
  };

  static Expected<std::shared_ptr<RobotPipeline>> create(Executor executor, Settings settings,
                                                         std::shared_ptr<BuildingMapSlot> map_slot,
                                                         std::shared_ptr<AnswerSink> answers, Metrics& metrics);

  // The session generation inputs are taken from (attach() makes the next).
  using Generation = std::uint32_t;
  Generation generation() const { return generation_.load(std::memory_order_acquire); }

  // The frame has passed SensorStreamChecks. May drop the oldest queued frame.
  // Inputs of another generation than the current one are ignored.
  void submit_frame(EncodedFrame frame, Clock::time_point received, Generation generation);
  void submit_yaw(const YawSample& yaw, Clock::time_point received, Generation generation);
  void submit_odometry(const OdomSample& odometry, Clock::time_point received, Generation generation);

  // Parks the pipeline: answers are kept (for resent frames) but sent
  // nowhere, and robot time stops until attach().
  void detach();
  // Answers go to `answers` from now on; returns the generation the new
  // session submits with (earlier generations' inputs are refused).
  Generation attach(std::shared_ptr<AnswerSink> answers);
  // Whether a session with these settings may continue this pipeline:
  // the same camera, mount, sync policy, floor and decoder.
  bool continues(const Settings& settings) const;
  // What the localizer has learnt as of its last answer (any thread).
  RobotLearning learning() const;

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
    Generation generation = 0;
  };
  struct QueuedSample {
    std::variant<YawSample, OdomSample> sample;
    Clock::time_point received;
    std::uint64_t sequence = 0;
    Generation generation = 0;
  };
  // A frame inside the localizer, waiting for its output.
  struct WaitingFrame {
    FrameKey key = 0;
    std::uint64_t frame_id = 0;
    Clock::time_point received;
    Generation generation = 0;
  };
  // An answer given, for a resent copy of its frame.
  struct RecentAnswer {
    std::uint64_t frame_id = 0;
    Generation generation = 0;  // of the frame
    // The session generation it reached (none: parked); a resent copy from
    // that session or an older one needs no second answer.
    std::optional<Generation> delivered;
    std::variant<PositionAnswer, NoFixAnswer> answer;
  };
  struct CurrentSink {
    std::shared_ptr<AnswerSink> sink;  // null while parked
    Generation generation = 0;
  };
  // Per sample stream: the newest time stamp given to the localizer, and
  // the one the previous generation ended with (resent samples up to it
  // are duplicates).
  struct StreamMark {
    Generation generation = 0;
    std::optional<TimeNs> last_t_ns;
    std::optional<TimeNs> resume_t_ns;
    // True when the sample is a resent copy of one already used.
    bool duplicate(TimeNs t_ns, Generation g);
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
  void save_learning(bool finishing);  // strand
  void arm_expiry();  // strand
  void note_robot_time(TimeNs t_ns, Clock::time_point received);  // strand
  TimeNs robot_now() const;  // strand
  void refuse(const InputRefusal& refusal);
  CurrentSink answers() const;
  // A resent frame: answered again, or left to its pending answer.
  bool resent_duplicate(const QueuedFrame& queued);  // strand

  boost::asio::strand<Executor> strand_;
  Settings settings_;
  RobotLocalizer localizer_;  // strand only
  std::shared_ptr<BuildingMapSlot> map_slot_;
  mutable std::mutex answers_mutex_;  // guards answers_ (submit_frame's evictions run on the I/O thread)
  std::shared_ptr<AnswerSink> answers_;  // null while parked
  Generation answers_generation_ = 0;    // the session answers_ belongs to
  Metrics& metrics_;
  std::atomic<Generation> generation_{0};

  std::mutex queue_mutex_;  // guards queue_, resent_, samples_, the frame ids, next_sequence_, drain_scheduled_, finishing_
  DropOldestQueue<QueuedFrame> queue_;
  // Frames a reconnected robot wrote again that the pipeline had received
  // before (frame id at most resend_horizon_id_): they wait here, not in
  // queue_, so that copies the strand will skip or answer from memory take
  // no place of a new frame in frames in flight. At most kMaxRecentAnswers
  // per reconnect (resend_budget_).
  std::deque<QueuedFrame> resent_;
  std::uint64_t newest_frame_id_ = 0;
  std::uint64_t resend_horizon_id_ = 0;
  std::size_t resend_budget_ = 0;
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
  bool parked_ = false;
  std::deque<RecentAnswer> recent_answers_;
  StreamMark yaw_mark_;
  StreamMark odometry_mark_;
  Clock::time_point learning_saved_at_{};
  int learning_saved_fixes_ = 0;  // mount + yaw-bias fixes at the last save

  std::atomic<std::uint64_t> unanswered_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> positions_{0};
  std::atomic<std::uint64_t> map_version_{0};
  mutable std::mutex calibration_mutex_;  // guards calibration_, learning_
  Calibration calibration_;
  RobotLearning learning_;
};

}  // namespace vlp::server
