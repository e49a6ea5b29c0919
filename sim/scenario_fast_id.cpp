// The calibration paper's Table 1 frequencies at its 29 us line time, seen
// while moving at 0.5 m/s: the paper's method missed the 4919.8 Hz LED (7
// rows per period) by 800 Hz here.

#include <numbers>

#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kLineTimeS = 29e-6;
constexpr double kSpeedMps = 0.5;
constexpr double kFirstFrameS = 0.5;

}  // namespace

Expected<ScenarioSpec> make_fast_id_scenario(const ScenarioOptions& options) {
  auto frames = scenario_size(options, 360, static_cast<int>(kMaxScenarioFrames), "frames");
  if (!frames.ok()) return frames.error();
  auto base = base_scenario(options, "fast-id",
                            "calibration paper Table 1 frequencies (1565.4-4919.8 Hz) at 29 us, robot at 0.5 m/s",
                            kLineTimeS);
  if (!base.ok()) return base.error();
  ScenarioSpec spec = std::move(*base);
  spec.map.leds = {make_led(1, 1565.4, 1.5, 1.5), make_led(2, 2025.8, 3.0, 1.7), make_led(3, 2869.9, 4.5, 1.3),
                   make_led(4, 4919.8, 6.0, 1.5)};
  spec.sensors.odom_speed_scale_error = 0.01;

  TrajectoryBuilder b(Pose2{0.5, 1.5, 0.0, 0.0});
  b.change_speed(kSpeedMps, 1.0).straight(6.5).change_speed(0.0, 1.0);
  b.turn_by(std::numbers::pi, 1.0);
  b.change_speed(kSpeedMps, 1.0).straight(6.5).change_speed(0.0, 1.0);
  if (Status s = finish_streaming_scenario(spec, b, kFirstFrameS, *frames); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
