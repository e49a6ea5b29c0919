#include "server/robot_pipeline.h"

#include <limits>

#include <boost/asio/post.hpp>
#include <spdlog/spdlog.h>

#include "proto/conversions.h"
#include "proto/result_codes.h"
#include "server/crop_decoding.h"
#include "server/wire_replies.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;

v1::NoFixReason to_wire(NoFixReason reason) {
  switch (reason) {
    case NoFixReason::kNoLed: return v1::NO_FIX_REASON_NO_LIGHT;
    case NoFixReason::kUnknownLed: return v1::NO_FIX_REASON_UNKNOWN_LED;
    case NoFixReason::kAmbiguous: return v1::NO_FIX_REASON_AMBIGUOUS_LED;
    case NoFixReason::kCutOff: return v1::NO_FIX_REASON_LED_CUT_OFF;
    case NoFixReason::kSyncTimeout: return v1::NO_FIX_REASON_NO_YAW;
    case NoFixReason::kSolverFailed: return v1::NO_FIX_REASON_SOLVER_FAILED;
    case NoFixReason::kNoMap: return v1::NO_FIX_REASON_NO_MAP;
  }
  return v1::NO_FIX_REASON_UNSPECIFIED;
}

// How long past the sync policy's own wait the expiry timer fires: the
// robot-clock estimate lags a little behind (frames are stamped at exposure).
constexpr auto kExpiryMargin = std::chrono::milliseconds(5);
// Robot-clock time the final expiry of finish() pretends has passed.
constexpr TimeNs kFinishHorizonNs = 3'600'000'000'000;

}  // namespace

Expected<std::shared_ptr<RobotPipeline>> RobotPipeline::create(Executor executor, Settings settings,
                                                               std::shared_ptr<BuildingMapSlot> map_slot,
                                                               std::weak_ptr<ReplySink> sink, Metrics& metrics) {
  Expected<RobotLocalizer> localizer = RobotLocalizer::create(settings.localizer);
  if (!localizer) return localizer.error();
  return std::shared_ptr<RobotPipeline>(new RobotPipeline(executor, std::move(settings), std::move(*localizer),
                                                          std::move(map_slot), std::move(sink), metrics));
}

RobotPipeline::RobotPipeline(Executor executor, Settings settings, RobotLocalizer localizer,
                             std::shared_ptr<BuildingMapSlot> map_slot, std::weak_ptr<ReplySink> sink,
                             Metrics& metrics)
    : strand_(asio::make_strand(executor)),
      settings_(std::move(settings)),
      localizer_(std::move(localizer)),
      map_slot_(std::move(map_slot)),
      sink_(std::move(sink)),
      metrics_(metrics),
      queue_(settings_.limits.max_frames_in_flight),
      expiry_timer_(strand_) {}

void RobotPipeline::send(std::vector<std::uint8_t> encoded) {
  if (auto sink = sink_.lock()) sink->deliver(std::move(encoded));
}

void RobotPipeline::refuse(const Refusal& refusal) {
  metrics_.count_error(refusal.code);
  send(encode_error(refusal));
}

void RobotPipeline::submit_frame(v1::Frame frame, Clock::time_point received) {
  std::optional<QueuedFrame> evicted;
  bool schedule = false;
  {
    std::lock_guard lock(queue_mutex_);
    if (finishing_) return;
    evicted = queue_.push(QueuedFrame{std::move(frame), received, next_sequence_++});
    if (!drain_scheduled_) drain_scheduled_ = schedule = true;
  }
  unanswered_.fetch_add(1, std::memory_order_relaxed);
  if (evicted) {
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
    dropped_.fetch_add(1, std::memory_order_relaxed);
    metrics_.frames_dropped.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t id = evicted->frame.frame_id();
    refuse(Refusal{v1::RESULT_CODE_FRAME_DROPPED,
                   "frame " + std::to_string(id) + " dropped: more than " +
                       std::to_string(settings_.limits.max_frames_in_flight) + " frames were waiting",
                   id, false});
  }
  if (schedule) asio::post(strand_, [self = shared_from_this()] { self->drain(); });
}

bool RobotPipeline::queue_sample(QueuedSample sample) {
  bool schedule = false;
  {
    std::lock_guard lock(queue_mutex_);
    if (finishing_) return true;
    if (samples_.size() >= kMaxQueuedSensorSamples) return false;
    sample.sequence = next_sequence_++;
    samples_.push_back(std::move(sample));
    if (!drain_scheduled_) drain_scheduled_ = schedule = true;
  }
  if (schedule) asio::post(strand_, [self = shared_from_this()] { self->drain(); });
  return true;
}

void RobotPipeline::submit_yaw(const v1::Yaw& yaw, Clock::time_point received) {
  if (!queue_sample(QueuedSample{YawSample{yaw.t_ns(), yaw.yaw_rad()}, received, 0})) {
    metrics_.sensor_samples_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void RobotPipeline::submit_odometry(const v1::Odometry& odometry, Clock::time_point received) {
  OdomSample sample;
  sample.t_ns = odometry.t_ns();
  sample.pose_odom = Pose2{odometry.x_m(), odometry.y_m(), 0.0, odometry.yaw_rad()};
  sample.forward_speed_mps = odometry.vx_mps();
  sample.yaw_rate_rad_per_s = odometry.wz_radps();
  if (!queue_sample(QueuedSample{sample, received, 0})) {
    metrics_.sensor_samples_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

std::optional<RobotPipeline::QueuedInput> RobotPipeline::pop_next() {
  const bool frame_first = !queue_.empty() && (samples_.empty() || queue_.front().sequence < samples_.front().sequence);
  if (frame_first) return QueuedInput(std::move(*queue_.pop()));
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
    note_robot_time(yaw->t_ns, queued.received);
    if (Status s = localizer_.add_yaw(*yaw); !s.ok()) {
      // The I/O thread checked order and finiteness; a refusal here means the
      // localizer is stricter, which is worth a log line but not a reply.
      spdlog::debug("robot {}: yaw refused by the localizer: {}", settings_.robot_id, s.error().message);
      return;
    }
    emit(localizer_.take_outputs());
    arm_expiry();
    return;
  }
  const OdomSample& odom = std::get<OdomSample>(queued.sample);
  note_robot_time(odom.t_ns, queued.received);
  if (Status s = localizer_.add_odometry(odom); !s.ok()) {
    spdlog::debug("robot {}: odometry refused by the localizer: {}", settings_.robot_id, s.error().message);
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
    spdlog::info("robot {}: map version {} -> {}", settings_.robot_id, applied_map_version_, snapshot.version);
  }
  localizer_.set_map(std::move(snapshot.map));
  applied_map_version_ = snapshot.version;
  have_map_ = has;
  map_version_.store(snapshot.version, std::memory_order_relaxed);
}

void RobotPipeline::process(QueuedFrame queued) {
  refresh_map();
  const v1::Frame& frame = queued.frame;
  note_robot_time(frame.t_ns(), queued.received);
  std::variant<DecodedCrops, Refusal> crops = decode_crops(frame, settings_.limits.max_crop_pixels);
  if (auto* refusal = std::get_if<Refusal>(&crops)) {
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
    metrics_.frames_refused.fetch_add(1, std::memory_order_relaxed);
    refuse(*refusal);
    return;
  }
  const DecodedCrops& decoded = std::get<DecodedCrops>(crops);
  Expected<FrameObservation> observation = decode_frame(decoded.frame, settings_.localizer.camera,
                                                       localizer_.map().get(), settings_.decoder, hint_for(frame.t_ns()));
  Expected<FrameKey> key = observation ? localizer_.add_frame_observation(std::move(*observation))
                                       : Expected<FrameKey>(observation.error());
  if (!key) {
    unanswered_.fetch_sub(1, std::memory_order_relaxed);
    metrics_.frames_refused.fetch_add(1, std::memory_order_relaxed);
    refuse(Refusal{proto::to_result_code(key.error().code, proto::ResultContext::kSensorData),
                   "frame " + std::to_string(frame.frame_id()) + ": " + key.error().message, frame.frame_id(), false});
    return;
  }
  waiting_.push_back(WaitingFrame{*key, frame.frame_id(), queued.received});
  emit(localizer_.take_outputs());
  expire_now();
  arm_expiry();
}

std::optional<PositionHint> RobotPipeline::hint_for(TimeNs frame_t_ns) const {
  if (settings_.hint_radius_m <= 0.0) return std::nullopt;
  const std::optional<PoseEstimate> last = localizer_.last_vlp_fix();
  if (!last || frame_t_ns < last->t_ns || frame_t_ns - last->t_ns > settings_.hint_max_age_ns) return std::nullopt;
  return PositionHint{Eigen::Vector2d(last->pose.x_m, last->pose.y_m), settings_.hint_radius_m};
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
  return *newest_robot_t_ns_ + since.count();
}

void RobotPipeline::expire_now() {
  if (localizer_.pending() == 0 || !newest_robot_t_ns_) return;
  emit(localizer_.expire(robot_now()));
}

void RobotPipeline::arm_expiry() {
  if (expiry_armed_ || localizer_.pending() == 0) return;
  expiry_armed_ = true;
  const SyncConfig& sync = settings_.localizer.sync;
  const TimeNs wait_ns = sync.policy == SyncPolicy::kFilter ? sync.filter_max_interval_ns : sync.interpolate_max_wait_ns;
  expiry_timer_.expires_after(std::chrono::nanoseconds(wait_ns) + kExpiryMargin);
  expiry_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    self->expiry_armed_ = false;
    if (ec) return;
    self->expire_now();
    self->arm_expiry();
  });
}

void RobotPipeline::emit(std::vector<LocalizerOutput> outputs) {
  for (LocalizerOutput& output : outputs) {
    // Outputs come in frame order, so the match is at (or near) the front.
    auto it = waiting_.begin();
    while (it != waiting_.end() && it->key != output.key) ++it;
    if (it == waiting_.end()) {
      spdlog::warn("robot {}: localizer output for unknown frame key {}", settings_.robot_id, output.key);
      continue;
    }
    const WaitingFrame waiting = *it;
    waiting_.erase(it);
    const auto latency = Clock::now() - waiting.received;
    const std::int64_t processing_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(latency).count();
    if (const Fix* fix = output.fix()) {
      v1::Position position;
      position.set_frame_id(waiting.frame_id);
      proto::PositionPayload payload;
      payload.t_ns = output.t_ns;
      payload.pose = fix->pose;
      payload.covariance = fix->covariance;
      payload.source = fix->source == FixSource::kVlp ? proto::PositionSource::kVlp : proto::PositionSource::kOdom;
      payload.led_ids = fix->led_ids;
      proto::ToProto(payload, &position);
      position.set_sync_gap_ns(fix->sync_gap_ns);
      position.set_map_version(applied_map_version_);
      position.set_processing_ns(processing_ns);
      metrics_.count_position(position.source());
      positions_.fetch_add(1, std::memory_order_relaxed);
      send(encode_message(proto::MessageType::kPosition, position));
    } else {
      const NoFix& miss = *output.no_fix();
      v1::NoFix no_fix;
      no_fix.set_frame_id(waiting.frame_id);
      no_fix.set_t_ns(output.t_ns);
      no_fix.set_reason(to_wire(miss.reason));
      no_fix.set_message(miss.message);
      metrics_.count_no_fix(no_fix.reason());
      send(encode_message(proto::MessageType::kNoFix, no_fix));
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
      self->emit(self->localizer_.expire(base + kFinishHorizonNs));
    }
    self->expiry_timer_.cancel();
    done();
  });
}

}  // namespace vlp::server
