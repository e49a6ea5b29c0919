#pragma once
// Writes a simulation as a recording folder (../shared/recording-format.md):
// recording.json (nominal calibration + a "simulator" key), map.json (unless
// a survey), frames.csv with images/, yaw.csv, odom.csv, truth.csv and, for
// surveys, slam.csv. Frames are rendered and PNG-encoded on `threads`
// threads; the bytes written do not depend on the thread count.

#include <cstddef>
#include <filesystem>
#include <functional>

#include "core/expected.h"
#include "sim/simulation.h"

namespace vlp::sim {

inline constexpr int kMaxWriterThreads = 64;
inline constexpr int kMaxCropMarginPx = 256;

struct OutputOptions {
  // Store only a crop around every light (as a robot would send) instead of
  // full frames; frames with no light in view then have no frames.csv row.
  bool crops = false;
  int crop_margin_px = 8;
  int threads = 1;
  int png_compression_level = 1;
  bool overwrite = false;
  // Called from the calling thread as frames complete (done, total).
  std::function<void(std::size_t, std::size_t)> progress;
};

struct OutputSummary {
  std::size_t frames = 0;         // rendered
  std::size_t images = 0;         // PNG files written
  std::size_t leds = 0;
  std::size_t other_lights = 0;
  std::size_t yaw_rows = 0;
  std::size_t odom_rows = 0;
  std::size_t truth_rows = 0;
  std::size_t slam_rows = 0;
  double elapsed_s = 0.0;
};

Expected<OutputSummary> write_recording(const Simulation& simulation, const std::filesystem::path& dir,
                                        const OutputOptions& options);

}  // namespace vlp::sim
