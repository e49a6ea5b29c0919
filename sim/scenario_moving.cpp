// A robot driving laps of a rounded rectangle under six LEDs at up to
// 0.8 m/s and 1 rad/s. Two LEDs close together on one side give handovers,
// the left side has none (odometry only), and one LED is switched off for
// most of the first lap (an outage).

#include <cmath>
#include <numbers>

#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kLineTimeS = 20e-6;
constexpr double kSpeedMps = 0.8;
constexpr double kCornerRadiusM = 0.8;  // 0.8 m/s on 0.8 m: 1 rad/s
constexpr double kRampS = 1.5;
constexpr double kFirstFrameS = 0.5;
// The loop: a 6 m x 3 m rectangle with corners rounded by kCornerRadiusM,
// starting at (1, 1) heading +x.
constexpr double kLoopX0 = 1.0, kLoopY0 = 1.0, kLoopLengthM = 6.0, kLoopWidthM = 3.0;
constexpr std::uint32_t kOutageLedId = 4;
constexpr double kOutageStartS = 8.0, kOutageEndS = 20.0;

}  // namespace

Expected<ScenarioSpec> make_moving_scenario(const ScenarioOptions& options) {
  auto frames = scenario_size(options, 1200, static_cast<int>(kMaxScenarioFrames), "frames");
  if (!frames.ok()) return frames.error();
  auto base = base_scenario(options, "moving",
                            "laps of a 6 m x 3 m loop at 0.8 m/s / 1 rad/s under 6 LEDs, outage of LED 4, handovers",
                            kLineTimeS);
  if (!base.ok()) return base.error();
  auto freqs = planned_frequencies(6, 1500.0, 5000.0, kLineTimeS);
  if (!freqs.ok()) return freqs.error();
  ScenarioSpec spec = std::move(*base);
  const auto& f = *freqs;
  spec.map.leds = {
      make_led(1, f[0], 2.6, 1.2),  make_led(2, f[3], 4.3, 0.8),   // bottom side: a handover pair
      make_led(3, f[1], 7.0, 2.5),                                // right side, alone
      make_led(4, f[4], 5.5, 4.1),  make_led(5, f[2], 3.8, 3.9),  // top side; 4 has an outage
      make_led(6, f[5], 2.0, 4.0),
  };
  spec.led_outages[kOutageLedId] = {OffInterval{kOutageStartS, kOutageEndS}};
  spec.sensors.yaw_bias_walk_rad_per_sqrt_s = 0.0005;
  spec.sensors.odom_speed_scale_error = 0.01;
  spec.sensors.odom_yaw_rate_scale_error = 0.005;
  spec.sensors.odom_yaw_rate_bias_radps = 0.002;

  const double needed_s = frames_end_s(spec.camera, kFirstFrameS, *frames);
  TrajectoryBuilder b(Pose2{kLoopX0, kLoopY0, 0.0, 0.0});
  b.change_speed(kSpeedMps, kRampS);
  const double straight_x = kLoopLengthM - 2.0 * kCornerRadiusM;
  const double straight_y = kLoopWidthM - 2.0 * kCornerRadiusM;
  // The ramp covered half its duration's distance of the first side.
  double first_side_m = straight_x - 0.5 * kSpeedMps * kRampS;
  while (b.time_s() + kRampS < needed_s) {
    b.straight(first_side_m).arc(std::numbers::pi / 2, kCornerRadiusM);
    b.straight(straight_y).arc(std::numbers::pi / 2, kCornerRadiusM);
    b.straight(straight_x).arc(std::numbers::pi / 2, kCornerRadiusM);
    b.straight(straight_y).arc(std::numbers::pi / 2, kCornerRadiusM);
    first_side_m = straight_x;
  }
  b.change_speed(0.0, kRampS);
  if (Status s = finish_streaming_scenario(spec, b, kFirstFrameS, *frames); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
