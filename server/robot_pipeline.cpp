#include "server/robot_pipeline.h"

#include <algorithm>
#include <limits>

#include <boost/asio/post.hpp>
#include <spdlog/spdlog.h>

#include "core/time_range.h"
#include "server/crop_decoding.h"
#include "server/log_fields.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;

// How long past the sync policy's own wait the expiry timer fires: the
// robot-clock estimate lags a little behind (frames are stamped at exposure).
constexpr auto kExpiryMargin = std::chrono::milliseconds(5);
// Robot-clock time the final expiry of finish() pretends has passed.
constexpr TimeNs kFinishHorizonNs = 3'600'000'000'000;

bool same_camera(const CameraModel& a, const CameraModel& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx_px == b.fx_px && a.fy_px == b.fy_px &&
         a.cx_px == b.cx_px && a.cy_px == b.cy_px && a.distortion == b.distortion && a.line_time_s == b.line_time_s &&
         a.exposure_s == b.exposure_s;
}

bool same_floor(const std::optional<FlatFloor>& a, const std::optional<FlatFloor>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || (a->z_m == b->z_m && a->sigma_m == b->sigma_m);
}

// A frame's answer as given, for a resent copy of the frame.
struct Reanswer {
  AnswerSink& sink;
  void operator()(const PositionAnswer& a) const { sink.position(a); }
  void operator()(const NoFixAnswer& a) const { sink.no_fix(a); }
};

}  // namespace

bool RobotPipeline::StreamMark::duplicate(TimeNs t_ns, Generation g) {
  if (g != generation) {
    // The first sample of a new session: what came before it was the
    // previous session's, and the SDK resends the tail of that.
    generation = g;
    resume_t_ns = last_t_ns;
  }
  if (resume_t_ns && t_ns <= *resume_t_ns) return true;
  last_t_ns = t_ns;
  return false;
}

Expected<std::shared_ptr<RobotPipeline>> RobotPipeline::create(Executor executor, Settings settings,
                                                               std::shared_ptr<BuildingMapSlot> map_slot,
                                                               std::shared_ptr<AnswerSink> answers, Metrics& metrics) {
  Expected<RobotLocalizer> localizer = RobotLocalizer::create(settings.localizer);
  if (!localizer) return localizer.error();
  if (settings.learning) {
    if (Status s = localizer->restore(*settings.learning); !s) {
      spdlog::warn("{} stored learning not used: {}", robot_log_tag(settings.robot_id), s.error().message);
    } else {
      const MountCorrection& c = localizer->mount_correction();
      spdlog::info("{} goes on from what it learnt before: mount roll {:+.3f} deg, pitch {:+.3f} deg, "
                   "disc scale {:+.2f} % ({} fixes), yaw bias over {} fixes",
                   robot_log_tag(settings.robot_id), c.roll_rad * 180.0 / 3.14159265358979323846,
                   c.pitch_rad * 180.0 / 3.14159265358979323846, c.diameter_scale * 100.0, c.fixes_used,
                   settings.learning->yaw_bias_fixes);
    }
  }
  return std::shared_ptr<RobotPipeline>(new RobotPipeline(executor, std::move(settings), std::move(*localizer),
                                                          std::move(map_slot), std::move(answers), metrics));
}

RobotPipeline::RobotPipeline(Executor executor, Settings settings, RobotLocalizer localizer,
                             std::shared_ptr<BuildingMapSlot> map_slot, std::shared_ptr<AnswerSink> answers,
                             Metrics& metrics)
    : strand_(asio::make_strand(executor)),
      settings_(std::move(settings)),
      localizer_(std::move(localizer)),
      map_slot_(std::move(map_slot)),
      answers_(std::move(answers)),
      metrics_(metrics),
      queue_(settings_.limits.max_frames_in_flight),
      expiry_timer_(strand_) {
  const RobotLearning learnt = localizer_.learning();
  learning_saved_fixes_ = learnt.mount.fixes_used + learnt.yaw_bias_fixes;  // what the store has already
  calibration_ = Calibration{localizer_.mount_correction(), localizer_.yaw_bias_rad()};
  learning_ = learnt;
}

RobotPipeline::CurrentSink RobotPipeline::answers() const {
  std::lock_guard lock(answers_mutex_);
  return CurrentSink{answers_, answers_generation_};
}

void RobotPipeline::refuse(const InputRefusal& refusal) {
  if (const CurrentSink current = answers(); current.sink) current.sink->refuse(refusal);
}

RobotLearning RobotPipeline::learning() const {
  std::lock_guard lock(calibration_mutex_);
  return learning_;
}

bool RobotPipeline::continues(const Settings& other) const {
  const LocalizerConfig& a = settings_.localizer;
  const LocalizerConfig& b = other.localizer;
  return same_camera(a.camera, b.camera) && a.mount.rotation == b.mount.rotation &&
         a.mount.translation_m == b.mount.translation_m && a.sync.policy == b.sync.policy &&
         same_floor(a.floor, b.floor) && a.hint.radius_m == b.hint.radius_m && a.hint.max_age_ns == b.hint.max_age_ns &&
         static_cast<bool>(settings_.save_learning) == static_cast<bool>(other.save_learning);
}

void RobotPipeline::detach() {
  {
    std::lock_guard lock(answers_mutex_);
    answers_.reset();
  }
  asio::post(strand_, [self = shared_from_this()] {
    // What the robot sent before its link dropped is used now, so that what
    // it taught is offered to the store at once; frames still waiting for
    // their yaw wait (parked: robot time stands still).
    self->drain();
    self->parked_ = true;
    self->expiry_timer_.cancel();
    self->save_learning(true);
  });
}

RobotPipeline::Generation RobotPipeline::attach(std::shared_ptr<AnswerSink> answers) {
  Generation next = 0;
  {
    // The generation changes under both locks: submit_* check it under
    // queue_mutex_, and an answer knows which session it reached.
    std::lock_guard queue_lock(queue_mutex_);
    std::lock_guard lock(answers_mutex_);
    next = generation_.fetch_add(1, std::memory_order_acq_rel) + 1;
    answers_ = std::move(answers);
    answers_generation_ = next;
    resend_horizon_id_ = newest_frame_id_;
    resend_budget_ = kMaxRecentAnswers;
  }
  asio::post(strand_, [self = shared_from_this()] {
    // Robot time went on while the robot was away, but the samples of that
    // time are on their way again: the waiting frames' clock resumes now.
    self->parked_ = false;
    self->newest_robot_t_received_ = Clock::now();
    self->arm_expiry();
  });
  return next;
}

RobotPipeline::Calibration RobotPipeline::calibration() const {
  std::lock_guard lock(calibration_mutex_);
  return calibration_;
}

void RobotPipeline::submit_frame(EncodedFrame frame, Clock::time_point received, Generation generation) {
  std::optional<QueuedFrame> evicted;
  bool schedule = false;
  {
    std::lock_guard lock(queue_mutex_);
    if (finishing_ || generation != generation_.load(std::memory_order_acquire)) return;
    const std::uint64_t id = frame.frame_id;
    QueuedFrame queued{std::move(frame), received, next_sequence_++, generation};
    if (id <= resend_horizon_id_ && resend_budget_ > 0) {
      --resend_budget_;
      resent_.push_back(std::move(queued));
    } else {
      evicted = queue_.push(std::move(queued));
    }
    newest_frame_id_ = std::max(newest_frame_id_, id);
    if (!drain_scheduled_) drain_scheduled_ = schedule = true;
  }
  unanswered_.fetch_add(1, std::memory_order_relaxed);
  if (evicted) {
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
    dropped_.fetch_add(1, std::memory_order_relaxed);
    metrics_.frames_dropped.fetch_add(1, std::memory_order_relaxed);
    refuse(frame_dropped(evicted->frame.frame_id, settings_.limits.max_frames_in_flight, ""));
  }
  if (schedule) asio::post(strand_, [self = shared_from_this()] { self->drain(); });
}

std::size_t RobotPipeline::queued_samples() {
  std::lock_guard lock(queue_mutex_);
  return samples_.size();
}

bool RobotPipeline::queue_sample(QueuedSample sample) {
  bool schedule = false;
  {
    std::lock_guard lock(queue_mutex_);
    if (finishing_ || sample.generation != generation_.load(std::memory_order_acquire)) return true;
    if (samples_.size() >= kMaxQueuedSensorSamples) return false;
    sample.sequence = next_sequence_++;
    samples_.push_back(std::move(sample));
    if (!drain_scheduled_) drain_scheduled_ = schedule = true;
  }
  if (schedule) asio::post(strand_, [self = shared_from_this()] { self->drain(); });
  return true;
}

void RobotPipeline::submit_yaw(const YawSample& yaw, Clock::time_point received, Generation generation) {
  if (!queue_sample(QueuedSample{yaw, received, 0, generation})) {
    metrics_.sensor_samples_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void RobotPipeline::submit_odometry(const OdomSample& odometry, Clock::time_point received,
                                    Generation generation) {
  if (!queue_sample(QueuedSample{odometry, received, 0, generation})) {
    metrics_.sensor_samples_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

std::optional<RobotPipeline::QueuedInput> RobotPipeline::pop_next() {
  // The oldest of the three queues' fronts, by arrival.
  constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t frame = queue_.empty() ? kNone : queue_.front().sequence;
  const std::uint64_t resent = resent_.empty() ? kNone : resent_.front().sequence;
  const std::uint64_t sample = samples_.empty() ? kNone : samples_.front().sequence;
  if (resent < frame && resent < sample) {
    QueuedInput next(std::move(resent_.front()));
    resent_.pop_front();
    return next;
  }
  if (frame < sample) return QueuedInput(std::move(*queue_.pop()));
  if (samples_.empty()) return std::nullopt;
  QueuedInput next(std::move(samples_.front()));
  samples_.pop_front();
  return next;
}

void RobotPipeline::process(QueuedInput input) {
  if (auto* frame = std::get_if<QueuedFrame>(&input)) {
    process(std::move(*frame));
  } else {
    process(std::get<QueuedSample>(input));
  }
}

void RobotPipeline::drain() {
  for (;;) {
    std::optional<QueuedInput> next;
    {
      std::lock_guard lock(queue_mutex_);
      next = pop_next();
      if (!next) {
        drain_scheduled_ = false;
        return;
      }
    }
    process(std::move(*next));
  }
}

void RobotPipeline::process(const QueuedSample& queued) {
  if (const auto* yaw = std::get_if<YawSample>(&queued.sample)) {
    if (yaw_mark_.duplicate(yaw->t_ns, queued.generation)) {
      metrics_.resent_inputs_skipped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    note_robot_time(yaw->t_ns, queued.received);
    if (Status s = localizer_.add_yaw(*yaw); !s.ok()) {
      // The I/O thread checked order and finiteness; a refusal here means the
      // localizer is stricter, which is worth a log line but not a reply.
      spdlog::debug("{} yaw refused by the localizer: {}", robot_log_tag(settings_.robot_id), s.error().message);
      return;
    }
    emit(localizer_.take_outputs());
    arm_expiry();
    return;
  }
  const OdomSample& odom = std::get<OdomSample>(queued.sample);
  if (odometry_mark_.duplicate(odom.t_ns, queued.generation)) {
    metrics_.resent_inputs_skipped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  note_robot_time(odom.t_ns, queued.received);
  if (Status s = localizer_.add_odometry(odom); !s.ok()) {
    spdlog::debug("{} odometry refused by the localizer: {}", robot_log_tag(settings_.robot_id), s.error().message);
    return;
  }
  emit(localizer_.take_outputs());
}

void RobotPipeline::refresh_map() {
  if (!map_slot_) return;
  MapSnapshot snapshot = map_slot_->current();
  const bool has = snapshot.map != nullptr;
  if (has == have_map_ && snapshot.version == applied_map_version_) return;
  if (has != have_map_ || applied_map_version_ != 0) {
    spdlog::info("{} map version {} -> {}", robot_log_tag(settings_.robot_id), applied_map_version_, snapshot.version);
  }
  localizer_.set_map(std::move(snapshot.map));
  applied_map_version_ = snapshot.version;
  have_map_ = has;
  map_version_.store(snapshot.version, std::memory_order_relaxed);
}

bool RobotPipeline::resent_duplicate(const QueuedFrame& queued) {
  const std::uint64_t id = queued.frame.frame_id;
  for (const WaitingFrame& w : waiting_) {
    if (w.frame_id == id && w.generation < queued.generation) return true;  // its answer is coming
  }
  for (RecentAnswer& r : recent_answers_) {
    if (r.frame_id != id || r.generation >= queued.generation) continue;
    // Answered to this session already (decided after it took over): once is enough.
    if (r.delivered && *r.delivered >= queued.generation) return true;
    if (const CurrentSink current = answers(); current.sink) {
      std::visit(Reanswer{*current.sink}, r.answer);
      r.delivered = current.generation;
    }
    return true;
  }
  return false;
}

void RobotPipeline::process(QueuedFrame queued) {
  if (resent_duplicate(queued)) {
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
    metrics_.resent_inputs_skipped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  refresh_map();
  const EncodedFrame& frame = queued.frame;
  note_robot_time(frame.t_ns, queued.received);
  auto refused = [&](const Error& error) {
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
    metrics_.frames_refused.fetch_add(1, std::memory_order_relaxed);
    refuse(InputRefusal{InputRefusal::Kind::kFrameRefused,
                        Error{error.code, "frame " + std::to_string(frame.frame_id) + ": " + error.message},
                        frame.frame_id});
  };
  Expected<DecodedCrops> crops = decode_crops(frame, settings_.limits.max_crop_pixels);
  if (!crops) return refused(crops.error());
  Expected<FrameLights> lights = decode_lights(crops->frame, settings_.localizer.camera, settings_.decoder);
  Expected<FrameKey> key = lights ? localizer_.add_frame(std::move(*lights)) : Expected<FrameKey>(lights.error());
  if (!key) return refused(key.error());
  waiting_.push_back(WaitingFrame{*key, frame.frame_id, queued.received, queued.generation});
  emit(localizer_.take_outputs());
  expire_now();
  arm_expiry();
}

void RobotPipeline::note_robot_time(TimeNs t_ns, Clock::time_point received) {
  if (!newest_robot_t_ns_ || t_ns >= *newest_robot_t_ns_) {
    newest_robot_t_ns_ = t_ns;
    newest_robot_t_received_ = received;
  }
}

TimeNs RobotPipeline::robot_now() const {
  if (!newest_robot_t_ns_) return std::numeric_limits<TimeNs>::min();
  const auto since = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - newest_robot_t_received_);
  return offset_ns(*newest_robot_t_ns_, since.count());
}

void RobotPipeline::expire_now() {
  if (parked_ || localizer_.pending() == 0 || !newest_robot_t_ns_) return;
  emit(localizer_.expire(robot_now()));
}

void RobotPipeline::arm_expiry() {
  if (parked_ || expiry_armed_ || localizer_.pending() == 0) return;
  expiry_armed_ = true;
  expiry_timer_.expires_after(std::chrono::nanoseconds(settings_.localizer.sync.max_wait_ns) + kExpiryMargin);
  expiry_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    self->expiry_armed_ = false;
    if (ec) return;
    self->expire_now();
    self->arm_expiry();
  });
}

void RobotPipeline::save_learning(bool finishing) {
  if (!settings_.save_learning) return;
  const RobotLearning learnt = localizer_.learning();
  const int fixes = learnt.mount.fixes_used + learnt.yaw_bias_fixes;
  if (fixes == learning_saved_fixes_) return;
  const auto now = Clock::now();
  if (!finishing && now - learning_saved_at_ < kLearningOfferInterval) return;
  learning_saved_at_ = now;
  learning_saved_fixes_ = fixes;
  settings_.save_learning(learnt);
}

void RobotPipeline::emit(std::vector<LocalizerOutput> outputs) {
  if (!outputs.empty()) {
    {
      std::lock_guard lock(calibration_mutex_);
      calibration_ = Calibration{localizer_.mount_correction(), localizer_.yaw_bias_rad()};
      learning_ = localizer_.learning();
    }
    save_learning(false);
  }
  const CurrentSink current = answers();
  AnswerSink* sink = current.sink.get();
  const std::optional<Generation> delivered =
      sink ? std::optional<Generation>(current.generation) : std::nullopt;
  const auto remember = [this, delivered](const WaitingFrame& w, std::variant<PositionAnswer, NoFixAnswer> answer) {
    recent_answers_.push_back(RecentAnswer{w.frame_id, w.generation, delivered, std::move(answer)});
    if (recent_answers_.size() > kMaxRecentAnswers) recent_answers_.pop_front();
  };
  for (LocalizerOutput& output : outputs) {
    // Outputs come in frame order, so the match is at (or near) the front.
    auto it = waiting_.begin();
    while (it != waiting_.end() && it->key != output.key) ++it;
    if (it == waiting_.end()) {
      spdlog::warn("{} localizer output for unknown frame key {}", robot_log_tag(settings_.robot_id), output.key);
      continue;
    }
    const WaitingFrame waiting = *it;
    waiting_.erase(it);
    const auto latency = Clock::now() - waiting.received;
    const std::int64_t processing_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(latency).count();
    if (const Fix* fix = output.fix()) {
      PositionAnswer answer{waiting.frame_id, output.t_ns, *fix, applied_map_version_, processing_ns};
      if (sink) sink->position(answer);
      remember(waiting, std::move(answer));
      positions_.fetch_add(1, std::memory_order_relaxed);
    } else {
      const NoFix& miss = *output.no_fix();
      NoFixAnswer answer{waiting.frame_id, output.t_ns, miss.reason, miss.message};
      if (sink) sink->no_fix(answer);
      remember(waiting, std::move(answer));
    }
    metrics_.frames_answered.fetch_add(1, std::memory_order_relaxed);
    metrics_.frame_latency.observe(latency);
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
  }
}

void RobotPipeline::finish(std::function<void()> done) {
  {
    std::lock_guard lock(queue_mutex_);
    finishing_ = true;
  }
  asio::post(strand_, [self = shared_from_this(), done = std::move(done)] {
    // Frames still queued are answered (not dropped): shutting down is not
    // overload. Samples queued with them are used first, in order.
    for (;;) {
      std::optional<QueuedInput> next;
      {
        std::lock_guard lock(self->queue_mutex_);
        next = self->pop_next();
      }
      if (!next) break;
      self->process(std::move(*next));
    }
    if (self->localizer_.pending() > 0) {
      const TimeNs base = self->newest_robot_t_ns_.value_or(0);
      self->emit(self->localizer_.expire(offset_ns(base, kFinishHorizonNs)));
    }
    self->expiry_timer_.cancel();
    self->save_learning(true);
    done();
  });
}

}  // namespace vlp::server
