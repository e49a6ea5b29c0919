#pragma once
// What the system tests share: a fresh temporary folder, and a short run of
// the simulator's `moving` scenario written as a crops recording and read
// back, which the tests stream to a real server.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "core/expected.h"
#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::testing {

inline std::filesystem::path temp_dir(const std::string& prefix, const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / (prefix + name + "-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  return dir;
}

// `frames` frames of the moving scenario (30 Hz, default seed) written to
// `dir` with crops, as a robot's SDK would have cropped them.
inline Expected<Recording> simulated_moving_run(const std::filesystem::path& dir, int frames) {
  sim::ScenarioOptions options;
  options.size = frames;
  Expected<sim::ScenarioSpec> spec = sim::make_scenario("moving", options);
  if (!spec) return spec.error();
  Expected<sim::Simulation> simulation = sim::Simulation::create(*spec, sim::SimulationOptions{});
  if (!simulation) return simulation.error();
  sim::OutputOptions out;
  out.crops = true;
  out.threads = 2;
  if (auto written = sim::write_recording(*simulation, dir, out); !written) return written.error();
  return read_recording(dir);
}

// Adds the crops of the recording's frame group starting at frames[index]
// (one time stamp) to `frame`, as PNG bytes straight from the files; false
// if one of them cannot be read.
inline bool add_recording_crops(const Recording& rec, std::size_t index, v1::Frame& frame) {
  const TimeNs t_ns = rec.frames[index].t_ns;
  for (std::size_t j = index; j < rec.frames.size() && rec.frames[j].t_ns == t_ns; ++j) {
    auto image = load_frame_image(rec, rec.frames[j]);
    if (!image.ok()) return false;
    std::ifstream in(rec.dir / rec.frames[j].image, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    v1::Crop* c = frame.add_crops();
    c->set_roi_x(rec.frames[j].roi_x);
    c->set_roi_y(rec.frames[j].roi_y);
    c->set_width_px(static_cast<std::uint32_t>(image->width_px));
    c->set_height_px(static_cast<std::uint32_t>(image->height_px));
    c->set_encoding(v1::IMAGE_ENCODING_PNG);
    c->set_data(bytes);
  }
  return true;
}

}  // namespace vlp::testing
