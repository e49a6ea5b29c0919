#include "tools/replay/replay.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <thread>

#include "recording/recording_csv.h"
#include "recording/recording_reader.h"

namespace vlp::replay {
namespace {

// Warnings kept verbatim; the rest are only counted.
constexpr std::size_t kMaxWarnings = 20;

// One camera frame: its frames.csv rows (one full frame, or its crops).
struct FrameGroup {
  TimeNs t_ns = 0;
  std::size_t first_row = 0;
  std::size_t rows = 0;
};

// A frame ready to decode: the pixels it owns and the crops that view them.
struct LoadedFrame {
  std::vector<GrayImage> images;
  FrameCrops crops;
  std::vector<std::size_t> crop_row;  // frames.csv row of each crop
  std::optional<Expected<FrameLights>> decoded;
};

std::vector<FrameGroup> group_frames(const std::vector<FrameRow>& rows) {
  std::vector<FrameGroup> groups;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (groups.empty() || groups.back().t_ns != rows[i].t_ns) groups.push_back(FrameGroup{rows[i].t_ns, i, 0});
    ++groups.back().rows;
  }
  return groups;
}

PositionRow to_row(const LocalizerOutput& out, const Fix& fix) {
  PositionRow r;
  r.t_ns = out.t_ns;
  r.x_m = fix.pose.x_m;
  r.y_m = fix.pose.y_m;
  r.z_m = fix.pose.z_m;
  r.yaw_rad = fix.pose.yaw_rad;
  r.source = fix.source == FixSource::kVlp ? PositionSource::kVlp : PositionSource::kOdom;
  r.led_ids = fix.led_ids;
  return r;
}

void warn(ReplayStats& stats, std::string message) {
  if (stats.warnings.size() < kMaxWarnings) stats.warnings.push_back(std::move(message));
}

}  // namespace

LocalizerConfig localizer_config(const Recording& recording, const ReplayOptions& options) {
  LocalizerConfig c;
  c.camera = recording.meta.camera;
  c.mount = recording.meta.mount;
  c.sync.policy = options.sync;
  c.floor = options.use_floor ? std::optional<FlatFloor>(FlatFloor{options.floor_z_m, options.floor_sigma_m})
                              : std::nullopt;
  c.yaw_bias.enabled = options.correct_yaw_bias;
  c.assembly = options.decoder.assembly;
  c.hint = options.hint;
  return c;
}

Expected<ReplayResult> replay_recording(const Recording& recording, const ReplayOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (options.threads < 1 || options.threads > kMaxReplayThreads)
    return make_error(ErrorCode::kInvalidArgument, "threads " + std::to_string(options.threads) +
                                                       " is outside [1, " + std::to_string(kMaxReplayThreads) + "]");
  std::shared_ptr<const LedMap> map;
  if (recording.map) map = std::make_shared<const LedMap>(*recording.map);
  auto created = RobotLocalizer::create(localizer_config(recording, options), map);
  if (!created) {
    return make_error(created.error().code,
                      (recording.dir / "recording.json").string() + ": " + created.error().message);
  }
  RobotLocalizer localizer = std::move(created).value();
  const CameraModel& camera = recording.meta.camera;
  RoiExtractor extractor(options.roi);

  ReplayResult result;
  ReplayStats& stats = result.stats;
  const std::vector<FrameGroup> groups = group_frames(recording.frames);
  stats.frames = groups.size();
  stats.images = recording.frames.size();

  // frames.csv rows of each frame's crops, until its output is collected.
  std::map<FrameKey, std::vector<std::size_t>> crop_rows;
  auto keep = [&](auto row) {
    if (Status s = check_output_row(row); !s) {
      ++stats.rows_dropped;
      warn(stats, "t_ns " + std::to_string(row.t_ns) + ": row left out: " + s.error().message);
      return false;
    }
    return true;
  };
  auto collect = [&](std::vector<LocalizerOutput> outputs) {
    for (const LocalizerOutput& out : outputs) {
      const auto rows = crop_rows.find(out.key);
      if (rows == crop_rows.end()) continue;  // every key is recorded before its frame can be answered
      for (const CropError& e : out.observation.crop_errors) {
        ++stats.crop_errors;
        warn(stats, recording.frames[rows->second[e.crop_index]].image + ": " + e.error.message);
      }
      for (const DecodedLight& l : out.observation.lights) {
        ++stats.lights;
        DetectionRow d;
        d.t_ns = out.t_ns;
        d.image = recording.frames[rows->second[l.crop_index]].image;
        d.led_id = l.detection.led_id;
        d.frequency_hz = l.detection.kind == LightKind::kModulated ? l.detection.frequency_hz : 0.0;
        d.u_px = l.detection.u_px;
        d.v_px = l.detection.v_px;
        d.diameter_px = std::max(0.0, l.detection.diameter_px);
        if (keep(d)) result.detections.push_back(std::move(d));
      }
      crop_rows.erase(rows);
      if (const Fix* fix = out.fix()) {
        ++(fix->source == FixSource::kVlp ? stats.vlp_fixes : stats.odom_positions);
        if (fix->vlp_miss) ++stats.no_fix_reasons[to_string(fix->vlp_miss->reason)];
        PositionRow row = to_row(out, *fix);
        if (keep(row)) result.positions.push_back(std::move(row));
      } else {
        ++stats.no_fix_reasons[to_string(std::get<NoFix>(out.result).reason)];
      }
    }
  };

  // Sensors in time order, odometry first at equal times (a yaw sample can
  // release a frame, which then needs the odometry of that instant).
  std::size_t yi = 0, oi = 0;
  Status sensor_error;
  auto feed_sensors_until = [&](TimeNs limit) {
    while (sensor_error.ok()) {
      const bool odom_next = oi < recording.odom.size() && recording.odom[oi].t_ns <= limit &&
                             (yi >= recording.yaw.size() || recording.odom[oi].t_ns <= recording.yaw[yi].t_ns);
      if (odom_next) {
        const OdomRow& o = recording.odom[oi++];
        sensor_error = localizer.add_odometry(
            OdomSample{o.t_ns, Pose2{o.x_m, o.y_m, 0.0, o.yaw_rad}, o.vx_mps, o.wz_radps});
        continue;
      }
      if (yi < recording.yaw.size() && recording.yaw[yi].t_ns <= limit) {
        const YawRow& y = recording.yaw[yi++];
        sensor_error = localizer.add_yaw(YawSample{y.t_ns, y.yaw_rad});
        collect(localizer.take_outputs());
        continue;
      }
      break;
    }
  };

  const TimeNs readout_ns = s_to_ns(camera.height_px * camera.line_time_s + camera.exposure_s);
  for (std::size_t begin = 0; begin < groups.size(); begin += kDecodeBatchFrames) {
    const std::size_t end = std::min(groups.size(), begin + kDecodeBatchFrames);
    // Load and extract sequentially: the ROI tracker follows frames in order.
    std::vector<LoadedFrame> batch(end - begin);
    for (std::size_t g = begin; g < end; ++g) {
      LoadedFrame& f = batch[g - begin];
      f.crops.t_ns = groups[g].t_ns;
      f.images.reserve(groups[g].rows);
      for (std::size_t r = groups[g].first_row; r < groups[g].first_row + groups[g].rows; ++r) {
        const FrameRow& row = recording.frames[r];
        auto image = load_frame_image(recording, row);
        if (!image) return make_error(image.error().code, image.error().message);
        f.images.push_back(std::move(image).value());
        const GrayImage& img = f.images.back();
        const bool full = row.roi_x == 0 && row.roi_y == 0 && img.width_px == camera.width_px &&
                          img.height_px == camera.height_px;
        if (!full) {
          f.crops.crops.push_back(FrameCrop{img.view(), Roi{row.roi_x, row.roi_y, img.width_px, img.height_px}});
          f.crop_row.push_back(r);
          continue;
        }
        ++stats.full_frames;
        // As the SDK does on board, with the frame's time.
        for (const Roi& roi : extractor.extract(img.view(), f.crops.t_ns)) {
          f.crops.crops.push_back(
              FrameCrop{img.view().crop(roi.x_px, roi.y_px, roi.width_px, roi.height_px), roi});
          f.crop_row.push_back(r);
        }
      }
      stats.crops_decoded += f.crops.crops.size();
    }

    // Decode in parallel: decode_lights is pure, and identification (which
    // depends on the robot's last fix) happens in the localizer, in order.
    const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(options.threads), batch.size());
    auto decode_range = [&](std::size_t worker) {
      for (std::size_t i = worker; i < batch.size(); i += workers)
        batch[i].decoded = decode_lights(batch[i].crops, camera, options.decoder.decoder);
    };
    if (workers <= 1) {
      decode_range(0);
    } else {
      std::vector<std::thread> pool;
      for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(decode_range, w);
      for (std::thread& t : pool) t.join();
    }

    for (std::size_t g = begin; g < end; ++g) {
      LoadedFrame& f = batch[g - begin];
      const TimeNs arrival = groups[g].t_ns + readout_ns;
      feed_sensors_until(arrival);
      if (!sensor_error.ok()) return sensor_error.error();
      collect(localizer.expire(arrival));

      FrameLights lights{groups[g].t_ns, {}, {}};
      if (f.decoded->ok()) {
        lights = std::move(f.decoded->value());
      } else {
        warn(stats, "frame t_ns " + std::to_string(groups[g].t_ns) + ": " + f.decoded->error().message);
      }
      auto key = localizer.add_frame(std::move(lights));
      if (!key) return key.error();
      crop_rows[*key] = std::move(f.crop_row);
      collect(localizer.take_outputs());
    }
  }
  feed_sensors_until(std::numeric_limits<TimeNs>::max());
  if (!sensor_error.ok()) return sensor_error.error();
  // Flush: every wait has run out once the recording is over.
  const TimeNs last = groups.empty() ? 0 : groups.back().t_ns;
  collect(localizer.expire(last + readout_ns + s_to_ns(10.0)));

  stats.mount = localizer.mount_correction();
  stats.yaw_bias_rad = localizer.yaw_bias_rad();
  stats.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace vlp::replay
