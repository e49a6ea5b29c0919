#include "calibration/recording_survey.h"

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "recording/recording_paths.h"
#include "recording/recording_reader.h"

namespace vlp::calibration {
namespace {

// Frames decoded per thread between two progress reports and feeds of the
// accumulator: bounds the decoded-but-not-added results held in memory.
constexpr std::size_t kFramesPerThreadPerBatch = 8;

struct FrameRows {
  std::size_t first = 0, count = 0;  // rows of frames.csv sharing one t_ns
};

struct DecodedFrame {
  Expected<FrameObservation> observation = make_error(ErrorCode::kInternal, "not decoded");
  std::size_t full_frames = 0;
  std::size_t crops = 0;
};

DecodedFrame decode_one(const Recording& rec, const FrameRows& rows, const RecordingSurveyOptions& o) {
  DecodedFrame out;
  const CameraModel& camera = rec.meta.camera;
  std::vector<GrayImage> images;
  images.reserve(rows.count);
  FrameCrops crops;
  crops.t_ns = rec.frames[rows.first].t_ns;
  for (std::size_t i = rows.first; i < rows.first + rows.count; ++i) {
    const FrameRow& row = rec.frames[i];
    auto image = load_frame_image(rec, row);
    if (!image) {
      out.observation = image.error();
      return out;
    }
    images.push_back(std::move(*image));
    const GrayImage& img = images.back();
    const bool full = row.roi_x == 0 && row.roi_y == 0 && img.width_px == camera.width_px &&
                      img.height_px == camera.height_px;
    if (full) {
      // A fresh extractor per frame is a full search every time: no state
      // carried between frames, so the threads cannot change the result.
      ++out.full_frames;
      RoiExtractor extractor(o.extractor);
      for (const Roi& roi : extractor.extract(img.view())) {
        crops.crops.push_back(FrameCrop{img.view().crop(roi.x_px, roi.y_px, roi.width_px, roi.height_px), roi});
      }
    } else {
      crops.crops.push_back(FrameCrop{img.view(), Roi{row.roi_x, row.roi_y, img.width_px, img.height_px}});
    }
  }
  if (crops.crops.size() > kMaxCropsPerFrame) crops.crops.resize(kMaxCropsPerFrame);
  out.crops = crops.crops.size();
  out.observation = decode_frame(crops, camera, nullptr, o.decoder);
  return out;
}

}  // namespace

Expected<SurveyAccumulator> survey_from_recording(const Recording& rec, const RecordingSurveyOptions& o,
                                                  RecordingDecodeStats* stats_out) {
  if (o.threads < 1 || o.threads > kMaxDecodeThreads) {
    return make_error(ErrorCode::kInvalidArgument, "decode threads " + std::to_string(o.threads) + " outside 1.." +
                                                       std::to_string(kMaxDecodeThreads));
  }
  const std::string slam_path = (rec.dir / kSlamCsvName).string();
  if (rec.slam.empty()) {
    return make_error(ErrorCode::kNotFound, slam_path +
                                                ": missing or empty: a survey needs the robot's SLAM poses to place "
                                                "the lights it sees");
  }
  if (rec.frames.empty()) {
    return make_error(ErrorCode::kNotFound, (rec.dir / kFramesCsvName).string() + ": no frames in the survey");
  }
  const TimeNs frames_first = rec.frames.front().t_ns, frames_last = rec.frames.back().t_ns;
  if (rec.slam.back().t_ns < frames_first || rec.slam.front().t_ns > frames_last) {
    return make_error(ErrorCode::kNoSolution,
                      slam_path + ": the SLAM poses (t_ns " + std::to_string(rec.slam.front().t_ns) + " .. " +
                          std::to_string(rec.slam.back().t_ns) + ") do not cover the frames (t_ns " +
                          std::to_string(frames_first) + " .. " + std::to_string(frames_last) +
                          "): are they on the robot's clock?");
  }
  auto acc = SurveyAccumulator::create(rec.meta.camera, rec.meta.mount, o.max_pose_gap_ns);
  if (!acc) return acc.error();
  for (std::size_t i = 0; i < rec.slam.size(); ++i) {
    const PoseRow& p = rec.slam[i];
    if (Status s = acc->add_slam_pose(p.t_ns, Pose2{p.x_m, p.y_m, p.z_m, p.yaw_rad}); !s) {
      return make_error(s.error().code, slam_path + ": line " + std::to_string(i + 2) + ": " + s.error().message);
    }
  }

  std::vector<FrameRows> frames;
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    if (frames.empty() || rec.frames[i].t_ns != rec.frames[frames.back().first].t_ns) frames.push_back({i, 0});
    ++frames.back().count;
  }
  RecordingDecodeStats stats;
  stats.frames = frames.size();
  stats.images = rec.frames.size();

  const std::size_t threads = static_cast<std::size_t>(o.threads);
  const std::size_t batch = threads * kFramesPerThreadPerBatch;
  std::vector<DecodedFrame> results;
  for (std::size_t begin = 0; begin < frames.size(); begin += batch) {
    const std::size_t end = std::min(frames.size(), begin + batch);
    results.assign(end - begin, DecodedFrame{});
    std::atomic<std::size_t> next{begin};
    auto work = [&] {
      for (std::size_t f = next++; f < end; f = next++) results[f - begin] = decode_one(rec, frames[f], o);
    };
    if (threads == 1) {
      work();
    } else {
      std::vector<std::thread> pool;
      for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(work);
      for (auto& t : pool) t.join();
    }
    for (DecodedFrame& r : results) {
      if (!r.observation) return r.observation.error();
      stats.full_frames += r.full_frames;
      stats.crops += r.crops;
      stats.crop_errors += r.observation->crop_errors.size();
      if (Status s = acc->add_frame_observation(*r.observation); !s) return s.error();
    }
    if (o.progress) o.progress(end, frames.size());
  }
  if (stats_out) *stats_out = stats;
  return acc;
}

}  // namespace vlp::calibration
