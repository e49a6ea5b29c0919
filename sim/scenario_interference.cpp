// Heavy interference: strip lights and plain ceiling discs, brighter than
// the LEDs and close to them, along a slow drive under three LEDs. No
// non-modulated light may ever be given an LED id.

#include <numbers>

#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kLineTimeS = 20e-6;
constexpr double kSpeedMps = 0.4;
constexpr double kFirstFrameS = 0.5;
constexpr double kLampDn = 320.0;  // saturates, as office lamps do at LED exposure times

}  // namespace

Expected<ScenarioSpec> make_interference_scenario(const ScenarioOptions& options) {
  auto frames = scenario_size(options, 450, static_cast<int>(kMaxScenarioFrames), "frames");
  if (!frames.ok()) return frames.error();
  auto base = base_scenario(options, "interference", "3 LEDs among strip lights and plain discs, driven under at 0.4 m/s",
                            kLineTimeS);
  if (!base.ok()) return base.error();
  auto freqs = planned_frequencies(3, 1500.0, 5000.0, kLineTimeS);
  if (!freqs.ok()) return freqs.error();
  ScenarioSpec spec = std::move(*base);
  spec.map.leds = {make_led(1, (*freqs)[0], 2.0, 1.5), make_led(2, (*freqs)[1], 4.0, 1.6),
                   make_led(3, (*freqs)[2], 6.0, 1.4)};
  const double z = kPaperCeilingHeightM;
  const double quarter = std::numbers::pi / 4;
  spec.interference = {
      make_strip_light(2.0, 2.1, z, 1.2, 0.08, 0.0, kLampDn),      make_strip_light(2.9, 1.5, z, 1.2, 0.08, 1.5708, kLampDn),
      make_strip_light(4.0, 0.9, z, 1.2, 0.10, 0.0, kLampDn),      make_strip_light(4.6, 2.2, z, 0.9, 0.06, quarter, kLampDn),
      make_strip_light(6.0, 2.1, z - 0.1, 1.5, 0.12, 0.0, kLampDn), make_disc_light(1.4, 1.0, z, 0.20, kLampDn),
      make_disc_light(3.3, 2.0, z, 0.15, kLampDn),                 make_disc_light(4.7, 1.2, z, 0.25, 240.0),
      make_disc_light(5.3, 1.7, z, 0.15, kLampDn),                 make_disc_light(6.7, 0.9, z, 0.30, 200.0),
  };
  spec.sensors.odom_speed_scale_error = 0.01;
  spec.sensors.odom_yaw_rate_bias_radps = 0.002;

  TrajectoryBuilder b(Pose2{1.0, 1.5, 0.0, 0.0});
  b.change_speed(kSpeedMps, 1.0).straight(5.6).change_speed(0.0, 1.0);
  b.turn_by(std::numbers::pi, 1.0);
  b.change_speed(kSpeedMps, 1.0).straight(5.6).change_speed(0.0, 1.0);
  if (Status s = finish_streaming_scenario(spec, b, kFirstFrameS, *frames); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
