#pragma once
// A scenario made ready to render: LED phases drawn, calibration errors
// applied (if asked), the renderer built. Frames can then be rendered in any
// order and on any thread; each depends only on the seed and its index.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/expected.h"
#include "recording/recording_types.h"
#include "sim/calibration_error.h"
#include "sim/frame_renderer.h"
#include "sim/scenario.h"

namespace vlp::sim {

struct SimulationOptions {
  std::uint64_t seed = 1;  // LED phases, noise, calibration errors, sensor noise
  bool calibration_error = false;
  CalibrationErrorParams calibration_error_params;
  // Draws the calibration errors; unset: `seed`. Separate so that several
  // calibration draws can be scored on one and the same scene and noise.
  std::optional<std::uint64_t> calibration_seed;
};

class Simulation {
 public:
  static Expected<Simulation> create(const ScenarioSpec& spec, const SimulationOptions& options);

  std::size_t frame_count() const { return frame_times_ns_.size(); }
  const std::vector<TimeNs>& frame_times_ns() const { return frame_times_ns_; }
  // Renders frame k (k < frame_count()).
  void render_frame(std::size_t k, RenderScratch& scratch, RenderedFrame& out) const;

  const ScenarioSpec& spec() const { return *spec_; }
  const SimulationOptions& options() const { return options_; }
  // What recording.json and map.json say, and what the images were rendered with.
  const Calibration& written() const { return written_; }
  const Calibration& rendered() const { return rendered_; }
  const SceneRenderer& renderer() const { return *renderer_; }
  // The phase of each LED in map order.
  const std::vector<double>& led_phases_s() const { return led_phases_s_; }

  // recording.json's content, with a "simulator" key holding the scenario,
  // seed, optics, sensor noise, LED phases and (with calibration errors) the
  // calibration really rendered.
  RecordingMeta recording_meta() const;

 private:
  Simulation() = default;
  std::shared_ptr<const ScenarioSpec> spec_;
  SimulationOptions options_;
  Calibration written_;
  Calibration rendered_;
  std::vector<double> led_phases_s_;
  std::vector<TimeNs> frame_times_ns_;
  std::shared_ptr<const SceneRenderer> renderer_;
};

}  // namespace vlp::sim
