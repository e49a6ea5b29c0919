// vlp-admin replay RECORDING: streams a recording through the SDK to a
// running vlp-server, as the robot that recorded it would have, writes the
// answers to positions.csv and, where truth.csv exists, prints the score
// (docs/admin-cli.md). With --survey it is a survey session instead: the
// frames and slam.csv's SLAM poses go into the server's survey of the
// building (docs/calibration.md), and the answers only pace the frames.
//
// The SDK drops the oldest frame or sample when its queue is full, which is
// right for a robot and wrong for a replay: every frame and sample of the
// recording must reach the server, or its answers would depend on the pace.
// So the replay never has more than kMaxFramesInFlight frames sent and
// unanswered, and never runs its samples more than kMaxSampleLeadNs of
// recording time ahead of the oldest unanswered frame (the server queues a
// robot's samples in a bounded queue too); at the real rate this only waits
// when the server is slower than the recording.

#include "admin/commands/replay_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <vlp/client.h>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "core/pose.h"
#include "core/yaw_synchronizer.h"
#include "evaluation/recording_score.h"
#include "tools/common/recording_to_sdk.h"
#include "evaluation/score_table.h"
#include "recording/recording_csv.h"
#include "recording/recording_paths.h"
#include "recording/recording_reader.h"

namespace vlp::admin {
namespace {

using Clock = std::chrono::steady_clock;

// Frames sent and not yet answered; below the SDK queue so none is dropped.
inline constexpr std::uint32_t kMaxFramesInFlight = 8;
inline constexpr std::uint32_t kSdkQueuedFrames = 2 * kMaxFramesInFlight;
// Samples ahead of the oldest unanswered frame, in recording time; the SDK's
// sample buffer holds more than this many seconds of a 1 kHz stream.
inline constexpr TimeNs kMaxSampleLeadNs = 1'000'000'000;
inline constexpr std::uint32_t kSdkBufferedSamples = 4000;
inline constexpr int kMaxSampleHoldMs = 1000;
inline constexpr double kMaxFloorHeightM = 100.0;
inline constexpr double kMaxRate = 1000.0;
inline constexpr int kProgressSteps = 10;

struct ReplayFlags {
  std::string recording;
  std::string out_dir;  // empty: the recording's folder
  double rate = 1.0;
  bool fast = false;
  std::string robot_id = "vlp-admin-replay";
  std::string credentials;
  std::string sync = "interpolate";
  int sample_hold_ms = 50;  // the SDK's ClientConfig::sample_hold
  // As vlp-replay: base_link on a flat floor at this height unless no_floor.
  double floor_z_m = 0.0;
  bool no_floor = false;
  bool survey = false;  // a survey session: frames and SLAM poses, no positions
  // Off (the default), the session neither starts from nor stores what the
  // server learnt about the robot id, so every replay of a recording gets
  // the same answers, those of vlp-replay (Hello.learning EPHEMERAL).
  bool keep_learning = false;
};

// What the callbacks (on the SDK's network thread) collect.
struct Answers {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<sdk::Position> positions;
  std::set<std::uint64_t> answered;  // frame ids with a Position or a NoFix
  std::size_t no_fixes = 0;
  // Per reason: how many, and the first message (what a user needs to see).
  std::map<std::string, std::pair<std::size_t, std::string>> no_fix_reasons;
  // Frames sent, oldest first, with their t_ns, until answered (front only).
  std::deque<std::pair<std::uint64_t, TimeNs>> sent;
};

sdk::SyncPolicy to_sdk(SyncPolicy policy) {
  switch (policy) {
    case SyncPolicy::kFilter: return sdk::SyncPolicy::kFilter;
    case SyncPolicy::kLatest: return sdk::SyncPolicy::kLatest;
    case SyncPolicy::kInterpolate: return sdk::SyncPolicy::kInterpolate;
  }
  return sdk::SyncPolicy::kServerDefault;
}

PositionSource from_sdk(sdk::PositionSource source) {
  switch (source) {
    case sdk::PositionSource::kOdom: return PositionSource::kOdom;
    case sdk::PositionSource::kFused: return PositionSource::kFused;
    case sdk::PositionSource::kVlp:
    case sdk::PositionSource::kUnspecified: break;
  }
  return PositionSource::kVlp;
}

sdk::ClientConfig client_config(const Recording& rec, const ReplayFlags& flags, const GlobalOptions& global,
                                SyncPolicy sync) {
  sdk::ClientConfig config;
  config.endpoints = {global.server};
  config.tls.plaintext = global.plain;
  config.tls.ca_file = global.ca_file;
  config.tls.server_name = global.server_name;
  config.tls.certificate_file = global.client_certificate;
  config.tls.private_key_file = global.client_key;
  config.robot_id = flags.robot_id;
  config.building = rec.meta.building;
  config.credentials = flags.credentials;
  config.camera = to_sdk(rec.meta.camera);
  config.mount = to_sdk(rec.meta.mount);
  config.sync_policy = to_sdk(sync);
  config.mode = flags.survey ? sdk::SessionMode::kSurvey : sdk::SessionMode::kPositioning;
  config.learning = flags.keep_learning ? sdk::LearningUse::kContinue : sdk::LearningUse::kEphemeral;
  config.max_queued_frames = kSdkQueuedFrames;
  config.max_buffered_samples = kSdkBufferedSamples;
  config.sample_hold = std::chrono::milliseconds(flags.sample_hold_ms);
  if (!flags.no_floor) config.floor_z_m = flags.floor_z_m;
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(global.timeout_s * 1000.0));
  config.connect_timeout = std::max(timeout, std::chrono::milliseconds(1));
  config.receive_timeout = std::max(config.receive_timeout, config.connect_timeout);
  // Ping stamps must come from the clock of the frame and yaw stamps: the
  // recording's, advancing at the replay's rate from its first sample.
  TimeNs t0 = rec.frames.empty() ? 0 : rec.frames.front().t_ns;
  if (!rec.yaw.empty()) t0 = std::min(t0, rec.yaw.front().t_ns);
  if (flags.survey && !rec.slam.empty()) t0 = std::min(t0, rec.slam.front().t_ns);
  const double rate = flags.fast ? 1.0 : flags.rate;
  const auto wall_start = Clock::now();
  config.clock_ns = [t0, rate, wall_start] {
    const double elapsed_ns = static_cast<double>(std::chrono::nanoseconds(Clock::now() - wall_start).count());
    return t0 + static_cast<std::int64_t>(elapsed_ns * rate);
  };
  return config;
}

// Refusals the server states in its handshake answer; anything else that
// keeps the client from connecting is a connection failure.
bool is_refusal(sdk::Result r) {
  switch (r) {
    case sdk::Result::kAuthenticationFailed:
    case sdk::Result::kUnknownBuilding:
    case sdk::Result::kInvalidCamera:
    case sdk::Result::kTooManyConnections:
    case sdk::Result::kUnsupportedVersion:
    case sdk::Result::kPermissionDenied:
    case sdk::Result::kShuttingDown:
      return true;
    default:
      return false;
  }
}

// A frame, yaw, odometry or SLAM sample in the order a live robot sends
// them: samples at their stamps, a frame once its readout has ended. A
// survey sends frames and SLAM poses only (the server uses nothing else).
struct Event {
  TimeNs send_t_ns;
  enum Kind { kYaw, kOdom, kSlam, kFrame } kind;
  std::size_t index;  // into rec.yaw / rec.odom / rec.slam / rec.frames (first row of the frame)
};

std::vector<Event> merged_events(const Recording& rec, bool survey) {
  const CameraModel& c = rec.meta.camera;
  const TimeNs readout_ns = s_to_ns(c.height_px * c.line_time_s + c.exposure_s);
  std::vector<Event> events;
  events.reserve(rec.yaw.size() + rec.odom.size() + rec.slam.size() + rec.frames.size());
  if (survey) {
    for (std::size_t i = 0; i < rec.slam.size(); ++i) events.push_back({rec.slam[i].t_ns, Event::kSlam, i});
  } else {
    for (std::size_t i = 0; i < rec.yaw.size(); ++i) events.push_back({rec.yaw[i].t_ns, Event::kYaw, i});
    for (std::size_t i = 0; i < rec.odom.size(); ++i) events.push_back({rec.odom[i].t_ns, Event::kOdom, i});
  }
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    if (i == 0 || rec.frames[i].t_ns != rec.frames[i - 1].t_ns) {
      events.push_back({rec.frames[i].t_ns + readout_ns, Event::kFrame, i});
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.send_t_ns < b.send_t_ns; });
  return events;
}

class Replayer {
 public:
  Replayer(CommandContext& ctx, const ReplayFlags& flags, const Recording& rec)
      : ctx_(ctx), flags_(flags), rec_(rec), timeout_(std::chrono::duration<double>(ctx.global.timeout_s)) {}

  int run() {
    auto sync = parse_sync_policy(flags_.sync);
    if (!sync) return usage(sync.error().message);
    if (!parse_endpoint(ctx_.global.server)) return usage("--server '" + ctx_.global.server + "' is not HOST:PORT");
    if (const std::string problem = tls_options_problem(ctx_.global); !problem.empty()) return usage(problem);

    sdk::ClientConfig config = client_config(rec_, flags_, ctx_.global, *sync);
    std::string problem;
    if (sdk::validate(config, &problem) != sdk::Result::kOk) {
      ctx_.err << "vlp-admin: " << (rec_.dir / kRecordingJsonName).string() << ": " << problem << "\n";
      return kExitBadFile;
    }
    sdk::Client client(std::move(config));
    sdk::Subscription positions = client.subscribe_positions([this](const sdk::Position& p) {
      std::lock_guard lock(answers_.mutex);
      answers_.positions.push_back(p);
      answers_.answered.insert(p.frame_id);
      answers_.changed.notify_all();
    });
    sdk::Subscription no_fixes = client.subscribe_no_fix([this](const sdk::NoFix& n) {
      std::lock_guard lock(answers_.mutex);
      ++answers_.no_fixes;
      auto& [count, first] = answers_.no_fix_reasons[sdk::to_string(n.reason)];
      if (count++ == 0) first = n.message;
      answers_.answered.insert(n.frame_id);
      answers_.changed.notify_all();
    });
    if (client.start() != sdk::Result::kOk) {
      ctx_.err << "vlp-admin: " << client.connection_status().message << "\n";
      return kExitBadFile;
    }
    const auto connect_wait = std::chrono::duration_cast<std::chrono::milliseconds>(timeout_);
    if (client.wait_connected(std::max(connect_wait, std::chrono::milliseconds(1))) != sdk::Result::kOk) {
      const sdk::ConnectionStatus status = client.connection_status();
      const std::string why = status.message.empty() ? sdk::to_string(status.last_error) : status.message;
      ctx_.err << "vlp-admin: replay: cannot connect to " << ctx_.global.server << " as robot '" << flags_.robot_id
               << "' of building '" << rec_.meta.building << "': " << why << "\n";
      return is_refusal(status.last_error) ? kExitRefused : kExitConnection;
    }

    if (int code = stream(client); code != kExitOk) return code;
    const bool all_answered = wait_for_answers(client);
    client.stop();
    return finish(client.stats(), all_answered);
  }

 private:
  int usage(const std::string& message) {
    ctx_.err << "vlp-admin: replay: " << message << "\n";
    return kExitUsage;
  }

  // The number of frames sent and not answered, counting those the server
  // or the SDK dropped as answered (they never will be). Caller holds
  // answers_.mutex; `stats` is read before taking it, so the SDK's locks are
  // never taken under ours.
  std::size_t in_flight(const sdk::ClientStats& stats) const {
    const std::size_t lost = static_cast<std::size_t>(stats.frames_dropped_server + stats.frames_dropped_queue);
    const std::size_t done = answers_.answered.size() + lost;
    return frames_sent_ > done ? frames_sent_ - done : 0;
  }

  // Waits until the oldest unanswered frame is within kMaxSampleLeadNs of a
  // sample stamped t_ns (or none is unanswered); false on timeout.
  bool wait_sample_lead(const sdk::Client& client, TimeNs t_ns) {
    const auto deadline = Clock::now() + timeout_;
    for (;;) {
      const sdk::ClientStats stats = client.stats();
      std::unique_lock lock(answers_.mutex);
      while (!answers_.sent.empty() && answers_.answered.count(answers_.sent.front().first) > 0) {
        answers_.sent.pop_front();
      }
      // Dropped frames are never answered: they only count while unanswered
      // frames remain in flight at all.
      const bool lead_ok = answers_.sent.empty() || t_ns - answers_.sent.front().second <= kMaxSampleLeadNs ||
                           in_flight(stats) == 0;
      if (lead_ok && stats.queued_samples < kSdkBufferedSamples / 2) return true;
      if (Clock::now() >= deadline) return false;
      answers_.changed.wait_for(lock, std::chrono::milliseconds(20));
    }
  }

  // Waits until fewer than `limit` frames are in flight; false on timeout.
  bool wait_in_flight_below(const sdk::Client& client, std::size_t limit) {
    const auto deadline = Clock::now() + timeout_;
    for (;;) {
      const sdk::ClientStats stats = client.stats();
      std::unique_lock lock(answers_.mutex);
      if (in_flight(stats) < limit) return true;
      if (Clock::now() >= deadline) return false;
      // Polled too: drops are counted in the SDK's stats, not signalled.
      answers_.changed.wait_for(lock, std::chrono::milliseconds(20));
    }
  }

  int stream(sdk::Client& client) {
    const std::vector<Event> events = merged_events(rec_, flags_.survey);
    std::size_t frames_total = 0;
    for (const Event& e : events) frames_total += e.kind == Event::kFrame ? 1 : 0;
    if (events.empty()) return kExitOk;

    const auto wall_start = Clock::now();
    const TimeNs t0 = events.front().send_t_ns;
    std::size_t next_progress = 1;
    for (const Event& e : events) {
      if (!flags_.fast) {
        const double offset_ns = static_cast<double>(e.send_t_ns - t0) / flags_.rate;
        std::this_thread::sleep_until(wall_start + std::chrono::nanoseconds(static_cast<std::int64_t>(offset_ns)));
      }
      sdk::Result r = sdk::Result::kOk;
      if (e.kind != Event::kFrame && !wait_sample_lead(client, e.send_t_ns)) {
        ctx_.err << "vlp-admin: replay: the server answered no frame within " << ctx_.global.timeout_s
                 << " s while samples waited\n";
        return kExitConnection;
      }
      if (e.kind == Event::kYaw) {
        const YawRow& y = rec_.yaw[e.index];
        r = client.send_yaw(y.t_ns, y.yaw_rad, to_sdk(y.source));
      } else if (e.kind == Event::kOdom) {
        const OdomRow& o = rec_.odom[e.index];
        r = client.send_odometry({o.t_ns, o.x_m, o.y_m, o.yaw_rad, o.vx_mps, o.wz_radps});
      } else if (e.kind == Event::kSlam) {
        const PoseRow& p = rec_.slam[e.index];
        r = client.send_slam_pose({p.t_ns, p.x_m, p.y_m, p.z_m, p.yaw_rad});
      } else {
        if (!wait_in_flight_below(client, kMaxFramesInFlight)) {
          ctx_.err << "vlp-admin: replay: the server answered none of the last " << kMaxFramesInFlight
                   << " frames within " << ctx_.global.timeout_s << " s\n";
          return kExitConnection;
        }
        if (int code = send_frame(client, e.index); code != kExitOk) return code;
        if (frames_sent_ * kProgressSteps >= next_progress * frames_total) {
          ctx_.err << "vlp-admin: replay: " << frames_sent_ << "/" << frames_total << " frames sent ("
                   << (frames_sent_ * 100 / frames_total) << " %)\n";
          while (next_progress * frames_total <= frames_sent_ * kProgressSteps) ++next_progress;
        }
        continue;
      }
      if (r != sdk::Result::kOk) {
        ctx_.err << "vlp-admin: replay: the SDK refused a "
                 << (e.kind == Event::kYaw ? "yaw" : e.kind == Event::kOdom ? "odometry" : "SLAM pose")
                 << " sample at t_ns " << e.send_t_ns << ": " << sdk::to_string(r) << "\n";
        return r == sdk::Result::kInvalidValue || r == sdk::Result::kTimestampOutOfOrder ? kExitBadFile
                                                                                          : kExitConnection;
      }
    }
    return kExitOk;
  }

  // One frame: a full sensor image through send_frame (the SDK finds the
  // LEDs), otherwise all the crops sharing its t_ns through send_crops.
  int send_frame(sdk::Client& client, std::size_t first) {
    const TimeNs t_ns = rec_.frames[first].t_ns;
    std::vector<GrayImage> images;
    for (std::size_t j = first; j < rec_.frames.size() && rec_.frames[j].t_ns == t_ns; ++j) {
      auto image = load_frame_image(rec_, rec_.frames[j]);
      if (!image) {
        ctx_.err << "vlp-admin: " << image.error().message << "\n";
        return kExitBadFile;
      }
      images.push_back(std::move(*image));
    }
    const FrameRow& row = rec_.frames[first];
    const GrayImage& img = images.front();
    const bool full = images.size() == 1 && row.roi_x == 0 && row.roi_y == 0 &&
                      img.width_px == rec_.meta.camera.width_px && img.height_px == rec_.meta.camera.height_px;
    std::uint64_t frame_id = 0;
    sdk::Result r = sdk::Result::kOk;
    if (full) {
      r = client.send_frame(t_ns, {img.pixels.data(), img.width_px, img.height_px, img.width_px}, &frame_id);
    } else {
      if (images.size() > sdk::kMaxCropsPerFrame) {
        ctx_.err << "vlp-admin: " << (rec_.dir / kFramesCsvName).string() << ": frame at t_ns " << t_ns << " has "
                 << images.size() << " crops, more than the " << sdk::kMaxCropsPerFrame << " the SDK sends\n";
        return kExitBadFile;
      }
      std::vector<sdk::Crop> crops;
      for (std::size_t k = 0; k < images.size(); ++k) {
        const FrameRow& f = rec_.frames[first + k];
        const GrayImage& c = images[k];
        crops.push_back({f.roi_x, f.roi_y, {c.pixels.data(), c.width_px, c.height_px, c.width_px}});
      }
      r = client.send_crops(t_ns, crops, &frame_id);
    }
    if (r != sdk::Result::kOk) {
      ctx_.err << "vlp-admin: replay: the SDK refused the frame at t_ns " << t_ns << " ("
               << rec_.frames[first].image << "): " << sdk::to_string(r) << "\n";
      return r == sdk::Result::kInvalidArgument || r == sdk::Result::kTimestampOutOfOrder ? kExitBadFile
                                                                                           : kExitConnection;
    }
    std::lock_guard lock(answers_.mutex);
    ++frames_sent_;
    answers_.sent.emplace_back(frame_id, t_ns);
    return kExitOk;
  }

  bool wait_for_answers(const sdk::Client& client) {
    return wait_in_flight_below(client, 1);
  }

  int finish(const sdk::ClientStats& stats, bool all_answered) {
    if (flags_.survey) return finish_survey(stats, all_answered);
    std::vector<PositionRow> rows;
    std::size_t no_fixes = 0;
    std::map<std::string, std::pair<std::size_t, std::string>> reasons;
    {
      std::lock_guard lock(answers_.mutex);
      no_fixes = answers_.no_fixes;
      reasons = answers_.no_fix_reasons;
      for (const sdk::Position& p : answers_.positions) {
        PositionRow row;
        row.t_ns = p.t_ns;
        row.x_m = p.x_m;
        row.y_m = p.y_m;
        row.z_m = p.z_m;
        row.yaw_rad = p.yaw_rad;
        row.source = from_sdk(p.source);
        row.led_ids = p.led_ids;
        rows.push_back(std::move(row));
      }
    }
    // positions.csv is in t_ns order; answers come in server order.
    std::stable_sort(rows.begin(), rows.end(), [](const PositionRow& a, const PositionRow& b) { return a.t_ns < b.t_ns; });

    const std::filesystem::path out = flags_.out_dir.empty() ? rec_.dir : std::filesystem::path(flags_.out_dir);
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) {
      ctx_.err << "vlp-admin: cannot create " << out.string() << ": " << ec.message() << "\n";
      return kExitBadFile;
    }
    const std::filesystem::path path = out / kPositionsCsvName;
    if (Status s = write_positions_csv(path, rows); !s) {
      ctx_.err << "vlp-admin: " << s.error().message << "\n";
      return kExitBadFile;
    }

    ctx_.out << "replayed " << frames_sent_ << " frames of '" << rec_.meta.building << "' to " << ctx_.global.server
             << ": " << rows.size() << " positions, " << no_fixes << " without a fix";
    const std::uint64_t dropped = stats.frames_dropped_server + stats.frames_dropped_queue;
    if (dropped > 0) ctx_.out << ", " << dropped << " dropped";
    ctx_.out << "\nwrote " << path.string() << "\n";
    for (const auto& [reason, entry] : reasons) {
      ctx_.out << "no fix (" << reason << "): " << entry.first << " frames, the first: " << entry.second << "\n";
    }
    if (!rec_.truth.empty()) {
      const evaluation::RecordingScore score = evaluation::score_recording(rec_, rows, {});
      if (score.positions) ctx_.out << "\n" << evaluation::format_position_table(*score.positions);
    }
    return unanswered_exit(all_answered);
  }

  int finish_survey(const sdk::ClientStats& stats, bool all_answered) {
    std::size_t added = 0;
    {
      std::lock_guard lock(answers_.mutex);
      added = answers_.no_fixes;  // a survey session answers each frame it added with a NoFix
    }
    ctx_.out << "streamed " << frames_sent_ << " frames and " << stats.slam_poses_sent << " SLAM poses of '"
             << rec_.meta.building << "' to " << ctx_.global.server << " for its survey: " << added << " frames added";
    const std::uint64_t dropped = stats.frames_dropped_server + stats.frames_dropped_queue;
    if (dropped > 0) ctx_.out << ", " << dropped << " dropped";
    if (stats.samples_dropped > 0) ctx_.out << ", " << stats.samples_dropped << " samples dropped";
    ctx_.out << "\nnext: vlp-admin survey status " << rec_.meta.building << "\n";
    return unanswered_exit(all_answered);
  }

  int unanswered_exit(bool all_answered) {
    if (!all_answered) {
      std::lock_guard lock(answers_.mutex);
      ctx_.err << "vlp-admin: replay: " << frames_sent_ - std::min(frames_sent_, answers_.answered.size())
               << " frames unanswered after " << ctx_.global.timeout_s << " s\n";
      return kExitConnection;
    }
    return kExitOk;
  }

  CommandContext& ctx_;
  const ReplayFlags& flags_;
  const Recording& rec_;
  std::chrono::duration<double> timeout_;
  Answers answers_;
  std::size_t frames_sent_ = 0;  // guarded by answers_.mutex
};

int run_replay(CommandContext& ctx, const ReplayFlags& flags) {
  // The server holds the map; a survey has none and needs no yaw.
  RecordingReadOptions options;
  options.require_map = false;
  options.require_yaw = !flags.survey;
  auto recording = read_recording(flags.recording, options);
  if (!recording) {
    ctx.err << "vlp-admin: " << recording.error().message << "\n";
    return kExitBadFile;
  }
  if (flags.survey && recording->slam.empty()) {
    ctx.err << "vlp-admin: " << (recording->dir / kSlamCsvName).string()
            << ": no SLAM poses; replay --survey streams the robot's SLAM poses with its frames\n";
    return kExitBadFile;
  }
  Replayer replayer(ctx, flags, *recording);
  return replayer.run();
}

}  // namespace

void register_replay_command(CLI::App& app, CommandContext& ctx) {
  auto flags = std::make_shared<ReplayFlags>();
  CLI::App* replay = app.add_subcommand(
      "replay", "stream a recording through the SDK to the server; write positions.csv and score it against truth.csv");
  replay->add_option("RECORDING", flags->recording, "recording folder (../shared/recording-format.md)")->required();
  auto* rate = replay->add_option("--rate", flags->rate, "speed relative to the recording's real rate")
                   ->check(CLI::Range(1e-3, kMaxRate))
                   ->capture_default_str();
  replay->add_flag("--fast", flags->fast, "as fast as the server answers")->excludes(rate);
  replay->add_option("-o,--out", flags->out_dir, "folder for positions.csv (default: the recording)");
  replay->add_option("--robot-id", flags->robot_id, "robot id in the handshake")->capture_default_str();
  replay->add_option("--credentials", flags->credentials, "a robot (or, with --survey, surveyor) credential of the recording's building")->envname("VLP_ROBOT_TOKEN");
  replay->add_option("--sample-hold-ms", flags->sample_hold_ms,
                     "how long the SDK holds samples to batch them with the next frame")
      ->check(CLI::Range(0, kMaxSampleHoldMs))
      ->capture_default_str();
  replay->add_option("--floor-z", flags->floor_z_m, "base_link height of the flat floor in the map frame, m (as vlp-replay)")
      ->check(CLI::Range(-kMaxFloorHeightM, kMaxFloorHeightM))
      ->capture_default_str();
  replay->add_flag("--no-floor", flags->no_floor, "do not assume a flat floor (depth from disc size only)");
  replay->add_option("--sync", flags->sync, "yaw synchronization policy")
      ->check(CLI::IsMember({"filter", "latest", "interpolate"}))
      ->capture_default_str();
  replay->add_flag("--survey", flags->survey,
                   "a survey session: frames and slam.csv's SLAM poses into the server's survey of the building");
  replay->add_flag("--keep-learning", flags->keep_learning,
                   "continue from what the server learnt about the robot id (mount tilt, yaw bias) and store what "
                   "this replay learns (default: neither, so replays repeat)")
      ->excludes("--survey");
  replay->callback([&ctx, flags] { ctx.action = [&ctx, flags] { return run_replay(ctx, *flags); }; });
}

}  // namespace vlp::admin
