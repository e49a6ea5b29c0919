#include "tools/demo_fleet/demo_robot.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/pose.h"
#include "tools/common/recording_to_sdk.h"

namespace vlp::demo {

namespace {

// Robot clocks start here rather than at 0 so that no time stamp is ever
// near zero or negative after the recording's own origin is subtracted.
constexpr TimeNs kRobotClockOriginNs = 1'000'000'000;
// Truth is looked up this far beyond its first/last row (the nearest row).
constexpr TimeNs kTruthSlackNs = 50'000'000;

sdk::ClientConfig client_config(const Recording& recording, const DemoRobotOptions& options) {
  sdk::ClientConfig config;
  config.endpoints = {options.server};
  config.tls = options.tls;
  config.robot_id = options.robot_id;
  config.building = recording.meta.building;
  config.credentials = options.credentials;
  config.camera = to_sdk(recording.meta.camera);
  config.mount = to_sdk(recording.meta.mount);
  config.sync_policy = sdk::SyncPolicy::kInterpolate;
  config.max_queued_frames = 8;
  return config;
}

}  // namespace

DemoRobot::DemoRobot(std::shared_ptr<const DemoRecording> recording, DemoRobotOptions options)
    : recording_(std::move(recording)), options_(std::move(options)), truth_(recording_->recording.truth) {}

DemoRobot::~DemoRobot() { stop(); }

bool DemoRobot::start(std::string* message) {
  client_ = std::make_unique<sdk::Client>(client_config(recording_->recording, options_));
  position_sub_ = client_->subscribe_positions([this](const sdk::Position& p) { on_position(p); });
  const sdk::Result result = client_->start();
  if (result != sdk::Result::kOk) {
    if (message != nullptr) *message = std::string(sdk::to_string(result)) + ": " + client_->connection_status().message;
    return false;
  }
  thread_ = std::thread([this] { stream(); });
  return true;
}

void DemoRobot::stop() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
  position_sub_.reset();
  if (client_) client_->stop();
}

void DemoRobot::stream() {
  const auto& events = recording_->events;
  const auto& rec = recording_->recording;
  if (events.empty()) return;
  // One pass of the recording, plus a frame's gap so the loop's first frame
  // does not share a time stamp with its last.
  const TimeNs period_ns = events.back().send_t_ns - events.front().send_t_ns + recording_->frame_interval_ns;
  const std::size_t first = std::min(events.size() - 1, static_cast<std::size_t>(options_.start_fraction *
                                                                                  static_cast<double>(events.size())));
  const TimeNs t_first_ns = events[first].send_t_ns;
  const auto wall_start = std::chrono::steady_clock::now();

  std::size_t i = first;
  std::int64_t loops = 0;
  std::vector<sdk::Crop> crops;
  // The recording ends somewhere else than it starts, so each loop moves the
  // robot from its last pose back to its first in no time. The odometry of
  // every loop is re-anchored so that it reports exactly that jump: then the
  // server's odometry carries the robot across the wrap the way the truth
  // goes, instead of by the recording's whole-run drift (tens of cm), and
  // what the demo shows is the system, not the replay's seam.
  Pose2 odom_anchor{};  // applied to the recording's odom poses: sent = anchor o recorded
  std::optional<Pose2> last_sent_odom;
  // The loop's first and last odometry rows (the events cover only the
  // camera frames' span of the recording).
  const OdomRow* first_odom = nullptr;
  const OdomRow* last_odom = nullptr;
  for (const DemoEvent& event : events) {
    if (event.kind != DemoEvent::Kind::kOdometry) continue;
    if (first_odom == nullptr) first_odom = &rec.odom[event.index];
    last_odom = &rec.odom[event.index];
  }
  const std::optional<Pose2> truth_at_end = last_odom ? truth_.at(last_odom->t_ns, kTruthSlackNs) : std::nullopt;
  const std::optional<Pose2> truth_at_start = first_odom ? truth_.at(first_odom->t_ns, kTruthSlackNs) : std::nullopt;
  while (!stopping_) {
    const DemoEvent& event = events[i];
    // Robot clock = recording clock shifted to start at the origin, plus one
    // period per completed loop: strictly increasing across the wrap.
    const TimeNs shift_ns = kRobotClockOriginNs - t_first_ns + loops * period_ns;
    const TimeNs elapsed_ns = event.send_t_ns + shift_ns - kRobotClockOriginNs;
    std::this_thread::sleep_until(wall_start + std::chrono::nanoseconds(elapsed_ns));
    robot_elapsed_ns_ = elapsed_ns;
    switch (event.kind) {
      case DemoEvent::Kind::kYaw: {
        const YawRow& yaw = rec.yaw[event.index];
        (void)client_->send_yaw(yaw.t_ns + shift_ns, yaw.yaw_rad, to_sdk(yaw.source));
        break;
      }
      case DemoEvent::Kind::kOdometry: {
        const OdomRow& o = rec.odom[event.index];
        const Pose2 sent = compose(odom_anchor, Pose2{o.x_m, o.y_m, 0.0, o.yaw_rad});
        last_sent_odom = sent;
        (void)client_->send_odometry(
            sdk::Odometry{o.t_ns + shift_ns, sent.x_m, sent.y_m, wrap_angle_rad(sent.yaw_rad), o.vx_mps, o.wz_radps});
        break;
      }
      case DemoEvent::Kind::kFrame: {
        const DemoFrame& frame = recording_->frames[event.index];
        crops.clear();
        for (const DemoCrop& crop : frame.crops) {
          crops.push_back(sdk::Crop{crop.roi_x_px, crop.roi_y_px,
                                    sdk::GrayImage{crop.image.pixels.data(), crop.image.width_px,
                                                   crop.image.height_px, crop.image.width_px}});
        }
        std::uint64_t frame_id = 0;
        if (client_->send_crops(frame.t_ns + shift_ns, crops, &frame_id) == sdk::Result::kOk) {
          std::lock_guard lock(mutex_);
          unanswered_[frame_id] = frame.t_ns;
          while (unanswered_.size() > kMaxUnansweredFrames) unanswered_.erase(unanswered_.begin());
        }
        break;
      }
    }
    if (++i == events.size()) {
      i = 0;
      ++loops;
      if (last_sent_odom && truth_at_end && truth_at_start && first_odom != nullptr) {
        // anchor o first_recorded = last_sent o (truth_end^-1 o truth_start)
        const Pose2 jump = compose(inverse(*truth_at_end), *truth_at_start);
        const Pose2 first_recorded{first_odom->x_m, first_odom->y_m, 0.0, first_odom->yaw_rad};
        odom_anchor = compose(compose(*last_sent_odom, jump), inverse(first_recorded));
      }
    }
  }
}

void DemoRobot::on_position(const sdk::Position& position) {
  std::lock_guard lock(mutex_);
  ++positions_;
  if (position.source == sdk::PositionSource::kVlp) ++vlp_fixes_;
  last_ = position;
  last_error_m_.reset();
  const auto it = unanswered_.find(position.frame_id);
  if (it == unanswered_.end()) return;
  if (const auto truth = truth_.at(it->second, kTruthSlackNs)) {
    const double error_m = std::hypot(position.x_m - truth->x_m, position.y_m - truth->y_m);
    last_error_m_ = error_m;
    if (errors_m_.size() < kMaxScoredPositions) errors_m_.push_back(error_m);
  }
  unanswered_.erase(it);
}

RobotSnapshot DemoRobot::snapshot() const {
  RobotSnapshot s;
  s.robot_id = options_.robot_id;
  s.t_s = static_cast<double>(robot_elapsed_ns_.load()) * 1e-9;
  if (client_) {
    const sdk::ConnectionStatus status = client_->connection_status();
    s.state = status.state;
    s.state_message = status.message;
    s.frames_sent = client_->stats().frames_sent;
  }
  std::lock_guard lock(mutex_);
  s.last = last_;
  s.last_error_m = last_error_m_;
  s.positions = positions_;
  return s;
}

RobotSummary DemoRobot::summary() const {
  RobotSummary s;
  s.robot_id = options_.robot_id;
  if (client_) {
    const sdk::ClientStats stats = client_->stats();
    s.frames = stats.frames_submitted;
    s.dropped = stats.frames_dropped_queue + stats.frames_dropped_server;
  }
  std::lock_guard lock(mutex_);
  s.positions = positions_;
  s.vlp_fixes = vlp_fixes_;
  s.errors_m = errors_m_;
  return s;
}

}  // namespace vlp::demo
