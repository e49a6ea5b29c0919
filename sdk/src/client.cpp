#include <vlp/client.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>

#include "proto/encode_message.h"
#include "sdk/src/callback_list.h"
#include "sdk/src/frame_pipeline.h"
#include "sdk/src/network_link.h"
#include "sdk/src/outbox.h"
#include "sdk/src/recorder.h"
#include "sdk/src/wire_messages.h"
#include "transport/tls_context.h"

namespace vlp::sdk {

using internal::CallbackList;

namespace {

// Time stamps of one sensor stream must increase strictly (the server and
// the recording format both refuse anything else).
struct StreamClock {
  std::int64_t last_t_ns = std::numeric_limits<std::int64_t>::min();
  bool accept(std::int64_t t_ns) {
    if (t_ns <= last_t_ns) return false;
    last_t_ns = t_ns;
    return true;
  }
};

bool valid_view(const GrayImage& image) {
  return image.pixels != nullptr && image.width_px > 0 && image.height_px > 0 && image.stride_bytes >= image.width_px;
}

vlp::YawSource to_recording(YawSource source) {
  switch (source) {
    case YawSource::kImu: return vlp::YawSource::kImu;
    case YawSource::kImuMag: return vlp::YawSource::kImuMag;
    case YawSource::kOdom: return vlp::YawSource::kOdom;
    case YawSource::kFused: return vlp::YawSource::kFused;
  }
  return vlp::YawSource::kImu;
}

}  // namespace

struct Client::Impl {
  explicit Impl(ClientConfig cfg)
      : config(std::move(cfg)),
        outbox(config.max_buffered_samples, config.max_queued_frames),
        positions(CallbackList<Position>::create()),
        no_fixes(CallbackList<NoFix>::create()),
        states(CallbackList<ConnectionStatus>::create()) {}

  enum class Phase { kIdle, kRunning, kStopped };

  const ClientConfig config;
  internal::Outbox outbox;
  internal::ServerLimits limits;
  internal::FramePipelineCounters pipeline_counters;
  internal::LinkCounters link_counters;
  std::shared_ptr<CallbackList<Position>> positions;
  std::shared_ptr<CallbackList<NoFix>> no_fixes;
  std::shared_ptr<CallbackList<ConnectionStatus>> states;

  // Guards everything below; never held while calling out or copying pixels.
  mutable std::mutex mutex;
  std::condition_variable status_changed;
  Phase phase = Phase::kIdle;
  ConnectionStatus status;
  std::optional<Position> latest;
  std::uint64_t next_frame_id = 1;  // 0 means "no frame" on the wire
  std::uint64_t frames_submitted = 0;
  StreamClock frame_clock, yaw_clock, odom_clock, slam_clock;

  std::unique_ptr<internal::Recorder> recorder;
  std::unique_ptr<internal::FramePipeline> pipeline;
  std::unique_ptr<internal::NetworkLink> link;

  Result start() {
    std::lock_guard lock(mutex);
    if (phase == Phase::kRunning) return Result::kOk;
    if (phase == Phase::kStopped) {
      status.message = "a stopped client cannot be started again";
      return Result::kInvalidArgument;
    }
    std::string why;
    if (const Result valid = validate(config, &why); valid != Result::kOk) {
      status.last_error = valid;
      status.message = why;
      return valid;
    }
    // The CA, and the client certificate if any, are read once, here: a
    // file that is missing or no PEM fails start() rather than every
    // connection attempt.
    std::shared_ptr<transport::TlsContext> tls;
    if (!config.tls.plaintext) {
      transport::TlsClientSettings settings{config.tls.ca_file, config.tls.server_name, config.tls.certificate_file,
                                            config.tls.private_key_file};
      auto made = transport::make_client_context(settings);
      if (!made) {
        status.last_error = Result::kInvalidArgument;
        status.message = made.error().message;
        return Result::kInvalidArgument;
      }
      tls = std::move(*made);
    }
    if (!config.recording_dir.empty()) {
      auto created = internal::Recorder::create(config);
      if (!created.ok()) {
        status.last_error = Result::kInvalidArgument;
        status.message = "recording_dir: " + created.error().message;
        return Result::kInvalidArgument;
      }
      recorder = std::move(*created);
    }
    internal::FramePipeline::RecordSink record_sink;
    if (recorder) {
      record_sink = [rec = recorder.get()](std::int64_t t_ns, const std::vector<internal::EncodedCrop>& crops) {
        rec->record_frame(t_ns, crops);
      };
    }
    link = std::make_unique<internal::NetworkLink>(
        config, std::move(tls), outbox, limits, link_counters,
        internal::LinkCallbacks{[this](const ConnectionStatus& s) { on_status(s); },
                                [this](const Position& p) { on_position(p); },
                                [this](const NoFix& n) { no_fixes->call(n); }});
    pipeline = std::make_unique<internal::FramePipeline>(
        config, limits, pipeline_counters,
        [this](internal::OutgoingMessage message) { push(std::move(message)); }, std::move(record_sink));
    pipeline->start();
    link->start();
    phase = Phase::kRunning;
    return Result::kOk;
  }

  void stop() {
    {
      std::lock_guard lock(mutex);
      if (phase != Phase::kRunning) {
        phase = Phase::kStopped;
        return;
      }
      phase = Phase::kStopped;
    }
    // Outside the lock: the threads' last callbacks take it.
    pipeline->stop();
    link->stop();
    if (recorder) recorder->close();  // writes what is queued
    status_changed.notify_all();
  }

  void push(internal::OutgoingMessage message) {
    if (outbox.push(std::move(message))) link->wake_writer();
  }

  void on_status(const ConnectionStatus& s) {
    {
      std::lock_guard lock(mutex);
      status = s;
    }
    status_changed.notify_all();
    states->call(s);
  }

  void on_position(const Position& p) {
    {
      std::lock_guard lock(mutex);
      latest = p;
    }
    positions->call(p);
  }

  // Checks the phase and a stream's clock, under the lock. kOk to go on.
  Result admit(StreamClock& clock, std::int64_t t_ns) {
    if (phase != Phase::kRunning) return Result::kNotConnected;
    if (!clock.accept(t_ns)) return Result::kTimestampOutOfOrder;
    return Result::kOk;
  }

  Result send_frame(std::int64_t t_ns, const GrayImage& frame, std::uint64_t* frame_id) {
    if (!valid_view(frame) || frame.width_px != config.camera.width_px ||
        frame.height_px != config.camera.height_px) {
      return Result::kInvalidArgument;
    }
    internal::FrameJob job;
    {
      std::lock_guard lock(mutex);
      if (const Result r = admit(frame_clock, t_ns); r != Result::kOk) return r;
      job.frame_id = next_frame_id++;
      ++frames_submitted;
    }
    job.t_ns = t_ns;
    job.full_frame = true;
    job.width_px = frame.width_px;
    job.height_px = frame.height_px;
    const auto row_bytes = static_cast<std::size_t>(frame.width_px);
    job.pixels = pipeline->take_buffer(row_bytes * static_cast<std::size_t>(frame.height_px));
    for (int y = 0; y < frame.height_px; ++y) {
      std::copy_n(frame.pixels + static_cast<std::ptrdiff_t>(y) * frame.stride_bytes, row_bytes,
                  job.pixels.begin() + static_cast<std::ptrdiff_t>(y) * frame.width_px);
    }
    if (frame_id != nullptr) *frame_id = job.frame_id;
    pipeline->submit(std::move(job));
    return Result::kOk;
  }

  Result send_crops(std::int64_t t_ns, std::span<const Crop> crops, std::uint64_t* frame_id) {
    if (crops.size() > kMaxCropsPerFrame) return Result::kInvalidArgument;
    for (const Crop& crop : crops) {
      if (!valid_view(crop.image) || crop.roi_x_px < 0 || crop.roi_y_px < 0 ||
          crop.roi_x_px + crop.image.width_px > config.camera.width_px ||
          crop.roi_y_px + crop.image.height_px > config.camera.height_px) {
        return Result::kInvalidArgument;
      }
    }
    internal::FrameJob job;
    {
      std::lock_guard lock(mutex);
      if (const Result r = admit(frame_clock, t_ns); r != Result::kOk) return r;
      job.frame_id = next_frame_id++;
      ++frames_submitted;
    }
    job.t_ns = t_ns;
    job.crops.reserve(crops.size());
    for (const Crop& crop : crops) {
      internal::OwnedCrop owned{crop.roi_x_px, crop.roi_y_px, crop.image.width_px, crop.image.height_px, {}};
      owned.pixels.resize(static_cast<std::size_t>(crop.image.width_px) * static_cast<std::size_t>(crop.image.height_px));
      for (int y = 0; y < crop.image.height_px; ++y) {
        std::copy_n(crop.image.pixels + static_cast<std::ptrdiff_t>(y) * crop.image.stride_bytes, crop.image.width_px,
                    owned.pixels.begin() + static_cast<std::ptrdiff_t>(y) * crop.image.width_px);
      }
      job.crops.push_back(std::move(owned));
    }
    if (frame_id != nullptr) *frame_id = job.frame_id;
    pipeline->submit(std::move(job));
    return Result::kOk;
  }

  template <typename Message>
  Result send_sample(StreamClock& clock, std::int64_t t_ns, proto::MessageType type, const Message& message) {
    {
      std::lock_guard lock(mutex);
      if (const Result r = admit(clock, t_ns); r != Result::kOk) return r;
    }
    auto bytes = proto::encode_message(type, message, proto::kDefaultMaxBodyBytes);
    if (!bytes.ok()) return Result::kInternal;
    push(internal::OutgoingMessage{internal::OutboxLane::kSamples, type, std::move(*bytes), 0, t_ns});
    return Result::kOk;
  }

  Result send_yaw(std::int64_t t_ns, double yaw_rad, YawSource source) {
    if (!std::isfinite(yaw_rad)) return Result::kInvalidValue;
    const Result r = send_sample(yaw_clock, t_ns, proto::MessageType::kYaw, internal::make_yaw(t_ns, yaw_rad, source));
    if (r == Result::kOk && recorder) recorder->record_yaw(YawRow{t_ns, yaw_rad, to_recording(source)});
    return r;
  }

  Result send_odometry(const Odometry& o) {
    if (!std::isfinite(o.x_m) || !std::isfinite(o.y_m) || !std::isfinite(o.yaw_rad) || !std::isfinite(o.vx_mps) ||
        !std::isfinite(o.wz_radps)) {
      return Result::kInvalidValue;
    }
    const Result r = send_sample(odom_clock, o.t_ns, proto::MessageType::kOdometry, internal::make_odometry(o));
    if (r == Result::kOk && recorder) {
      recorder->record_odom(OdomRow{o.t_ns, o.x_m, o.y_m, o.yaw_rad, o.vx_mps, o.wz_radps});
    }
    return r;
  }

  Result send_slam_pose(const SlamPose& p) {
    if (config.mode != SessionMode::kSurvey) return Result::kInvalidArgument;
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m) || !std::isfinite(p.yaw_rad)) {
      return Result::kInvalidValue;
    }
    const Result r = send_sample(slam_clock, p.t_ns, proto::MessageType::kSlamPose, internal::make_slam_pose(p));
    if (r == Result::kOk && recorder) recorder->record_slam(PoseRow{p.t_ns, p.x_m, p.y_m, p.z_m, p.yaw_rad});
    return r;
  }

  ClientStats stats() const {
    ClientStats s;
    const auto load = [](const std::atomic<std::uint64_t>& v) { return v.load(std::memory_order_relaxed); };
    const internal::OutboxCounts outbox_counts = outbox.counts();
    // Set once by start() and kept until destruction; read under the lock
    // so a concurrent start() is seen whole.
    const internal::Recorder* rec = nullptr;
    const internal::FramePipeline* pipe = nullptr;
    const internal::NetworkLink* net = nullptr;
    {
      std::lock_guard lock(mutex);
      s.frames_submitted = frames_submitted;
      rec = recorder.get();
      pipe = pipeline.get();
      net = link.get();
    }
    s.frames_dropped_queue = load(pipeline_counters.dropped) + outbox_counts.frames_dropped;
    s.frames_sent = load(link_counters.frames_sent);
    s.frames_dropped_server = load(link_counters.frames_dropped_server);
    s.crops_sent = load(link_counters.crops_sent);
    s.crops_skipped = load(pipeline_counters.crops_skipped);
    s.errors_received = load(link_counters.errors_received);
    s.yaw_sent = load(link_counters.yaw_sent);
    s.odometry_sent = load(link_counters.odometry_sent);
    s.slam_poses_sent = load(link_counters.slam_poses_sent);
    s.samples_dropped = outbox_counts.samples_dropped;
    s.bytes_sent = load(link_counters.bytes_sent);
    s.bytes_received = load(link_counters.bytes_received);
    s.connects = load(link_counters.connects);
    s.frames_resent = load(link_counters.frames_resent);
    s.recording_errors = rec != nullptr ? rec->errors() : 0;
    s.queued_frames = outbox_counts.frames_queued + (pipe != nullptr ? pipe->queued() : 0);
    s.queued_samples = outbox_counts.samples_queued;
    if (net != nullptr) {
      if (auto clock = net->clock_offset()) {
        s.clock_offset_valid = true;
        s.clock_offset_ns = clock->offset_ns;
        s.round_trip_ns = clock->round_trip_ns;
      }
    }
    return s;
  }
};

Client::Client(ClientConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

Client::~Client() { stop(); }

Result Client::start() { return impl_->start(); }

void Client::stop() { impl_->stop(); }

Result Client::wait_connected(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  const bool done = impl_->status_changed.wait_for(lock, timeout, [this] {
    return impl_->phase != Impl::Phase::kRunning || impl_->status.state == ConnectionState::kConnected;
  });
  if (impl_->phase != Impl::Phase::kRunning) return Result::kNotConnected;
  return done ? Result::kOk : Result::kTimeout;
}

Result Client::send_frame(std::int64_t t_ns, const GrayImage& frame, std::uint64_t* frame_id) {
  return impl_->send_frame(t_ns, frame, frame_id);
}

Result Client::send_crops(std::int64_t t_ns, std::span<const Crop> crops, std::uint64_t* frame_id) {
  return impl_->send_crops(t_ns, crops, frame_id);
}

Result Client::send_yaw(std::int64_t t_ns, double yaw_rad, YawSource source) {
  return impl_->send_yaw(t_ns, yaw_rad, source);
}

Result Client::send_odometry(const Odometry& odometry) { return impl_->send_odometry(odometry); }

Result Client::send_slam_pose(const SlamPose& pose) { return impl_->send_slam_pose(pose); }

Subscription Client::subscribe_positions(std::function<void(const Position&)> callback) {
  return impl_->positions->subscribe(std::move(callback));
}

Subscription Client::subscribe_no_fix(std::function<void(const NoFix&)> callback) {
  return impl_->no_fixes->subscribe(std::move(callback));
}

Subscription Client::subscribe_connection_state(std::function<void(const ConnectionStatus&)> callback) {
  return impl_->states->subscribe(std::move(callback));
}

std::optional<Position> Client::latest_position() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->latest;
}

ConnectionState Client::connection_state() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->status.state;
}

ConnectionStatus Client::connection_status() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->status;
}

ClientStats Client::stats() const { return impl_->stats(); }

}  // namespace vlp::sdk
