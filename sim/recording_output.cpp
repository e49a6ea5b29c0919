#include "sim/recording_output.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "codec/png_file.h"
#include "recording/map_file.h"
#include "recording/recording_writer.h"
#include "sim/sensor_streams.h"

namespace vlp::sim {
namespace {

std::string image_name(std::size_t frame, std::optional<std::size_t> crop) {
  char buf[64];
  if (crop) {
    std::snprintf(buf, sizeof buf, "images/%06zu_%02zu.png", frame, *crop);
  } else {
    std::snprintf(buf, sizeof buf, "images/%06zu.png", frame);
  }
  return buf;
}

// Renders frame k and writes its image(s); returns its frames.csv rows.
Expected<std::vector<FrameRow>> produce_frame(const Simulation& sim, std::size_t k, const std::filesystem::path& dir,
                                              const OutputOptions& options, RenderScratch& scratch,
                                              RenderedFrame& frame) {
  sim.render_frame(k, scratch, frame);
  const TimeNs t_ns = sim.frame_times_ns()[k];
  std::vector<FrameRow> rows;
  if (!options.crops) {
    FrameRow row{t_ns, image_name(k, std::nullopt), 0, 0};
    if (Status s = write_png_file(dir / row.image, frame.image.view(), options.png_compression_level); !s.ok())
      return s.error();
    rows.push_back(std::move(row));
    return rows;
  }
  const int w = frame.image.width_px, h = frame.image.height_px, m = options.crop_margin_px;
  for (std::size_t i = 0; i < frame.lights.size(); ++i) {
    const Roi& b = frame.lights[i].box;
    const int x0 = std::max(0, b.x_px - m), y0 = std::max(0, b.y_px - m);
    const int x1 = std::min(w, b.x_px + b.width_px + m), y1 = std::min(h, b.y_px + b.height_px + m);
    FrameRow row{t_ns, image_name(k, i), x0, y0};
    const GrayImageView crop = frame.image.view().crop(x0, y0, x1 - x0, y1 - y0);
    if (Status s = write_png_file(dir / row.image, crop, options.png_compression_level); !s.ok()) return s.error();
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

Expected<OutputSummary> write_recording(const Simulation& sim, const std::filesystem::path& dir,
                                        const OutputOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (options.threads < 1 || options.threads > kMaxWriterThreads)
    return make_error(ErrorCode::kInvalidArgument, "threads " + std::to_string(options.threads) + " outside 1.." +
                                                       std::to_string(kMaxWriterThreads));
  if (options.crop_margin_px < 0 || options.crop_margin_px > kMaxCropMarginPx)
    return make_error(ErrorCode::kInvalidArgument, "crop margin " + std::to_string(options.crop_margin_px) +
                                                       " px outside 0.." + std::to_string(kMaxCropMarginPx));
  const ScenarioSpec& spec = sim.spec();
  RecordingWriterOptions writer_options;
  writer_options.png_compression_level = options.png_compression_level;
  writer_options.overwrite = options.overwrite;
  std::optional<LedMap> map;
  if (spec.write_map) map = sim.written().map;
  auto writer = RecordingWriter::create(dir, sim.recording_meta(), map, writer_options);
  if (!writer.ok()) return writer.error();
  if (!spec.write_map) {
    // A survey has no map.json; keep the map it was rendered from beside it
    // (not part of the format) so calibration can be compared with it.
    if (Status s = write_map_file(dir / "reference-map.json", sim.rendered().map); !s.ok()) return s.error();
  }

  // Frames: workers take indices in order; rows are appended in frame order
  // once all are done, so the output is independent of scheduling.
  const std::size_t total = sim.frame_count();
  std::vector<std::vector<FrameRow>> rows(total);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::size_t done = 0;
  std::optional<Error> first_error;
  auto worker = [&] {
    RenderScratch scratch;
    RenderedFrame frame;
    for (std::size_t k = next++; k < total && !failed; k = next++) {
      auto produced = produce_frame(sim, k, dir, options, scratch, frame);
      std::lock_guard lock(mutex);
      if (!produced.ok()) {
        if (!first_error) first_error = produced.error();
        failed = true;
      } else {
        rows[k] = std::move(*produced);
      }
      ++done;
      cv.notify_one();
    }
  };
  const auto thread_count = static_cast<std::size_t>(std::min<std::size_t>(static_cast<std::size_t>(options.threads), std::max<std::size_t>(total, 1)));
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < thread_count; ++i) threads.emplace_back(worker);
  {
    std::unique_lock lock(mutex);
    std::size_t reported = 0;
    while (done < total && !failed) {
      cv.wait(lock, [&] { return done != reported || failed; });
      reported = done;
      if (options.progress) {
        lock.unlock();
        options.progress(reported, total);
        lock.lock();
      }
    }
  }
  for (auto& t : threads) t.join();
  if (first_error) return *first_error;

  OutputSummary summary;
  summary.frames = total;
  for (const auto& frame_rows : rows) {
    for (const auto& row : frame_rows) {
      if (Status s = writer->append_frame(row); !s.ok()) return s.error();
      ++summary.images;
    }
  }

  auto streams = simulate_sensor_streams(spec.trajectory, spec.sensors, spec.start_ns, sim.frame_times_ns(),
                                         spec.write_slam, sim.options().seed);
  if (!streams.ok()) return streams.error();
  for (const auto& r : streams->yaw)
    if (Status s = writer->append_yaw(r); !s.ok()) return s.error();
  for (const auto& r : streams->odom)
    if (Status s = writer->append_odom(r); !s.ok()) return s.error();
  for (const auto& r : streams->truth)
    if (Status s = writer->append_truth(r); !s.ok()) return s.error();
  for (const auto& r : streams->slam)
    if (Status s = writer->append_slam(r); !s.ok()) return s.error();
  if (Status s = writer->close(); !s.ok()) return s.error();

  summary.leds = spec.map.leds.size();
  summary.other_lights = spec.interference.size();
  summary.yaw_rows = streams->yaw.size();
  summary.odom_rows = streams->odom.size();
  summary.truth_rows = streams->truth.size();
  summary.slam_rows = streams->slam.size();
  summary.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace vlp::sim
