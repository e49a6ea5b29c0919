#pragma once
// What the system tests share: a fresh temporary folder, and a short run of
// the simulator's `moving` scenario written as a crops recording and read
// back, which the tests stream to a real server.

#include <filesystem>
#include <random>
#include <string>

#include "core/expected.h"
#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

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

}  // namespace vlp::testing
