// A calibration survey (issue 4): a robot with SLAM drives a lawn-mower
// pattern under 8 LEDs (1.5-5 kHz planned for a 29 us line time). The
// recording has slam.csv with 1.5 cm / 0.5 degree noise and no map.json;
// truth.csv and recording.json's "simulator" key keep the real map's source.

#include <numbers>

#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kLineTimeS = 29e-6;
constexpr double kSpeedMps = 0.5;
constexpr double kFirstFrameS = 0.5;
constexpr double kRowSpacingM = 2.0;
constexpr double kColumnSpacingM = 2.0;

}  // namespace

Expected<ScenarioSpec> make_survey_scenario(const ScenarioOptions& options) {
  auto frames = scenario_size(options, 1200, static_cast<int>(kMaxScenarioFrames), "frames");
  if (!frames.ok()) return frames.error();
  auto base = base_scenario(options, "survey",
                            "calibration survey: 8 LEDs at 1.5-5 kHz, 29 us, lawn-mower drive, slam.csv, no map.json",
                            kLineTimeS);
  if (!base.ok()) return base.error();
  auto freqs = planned_frequencies(8, 1500.0, 5000.0, kLineTimeS);
  if (!freqs.ok()) return freqs.error();
  ScenarioSpec spec = std::move(*base);
  // Frequencies interleaved so neighbours differ strongly.
  const int order[8] = {0, 4, 1, 5, 2, 6, 3, 7};
  for (int i = 0; i < 8; ++i) {
    const double x = 1.5 + kColumnSpacingM * (i % 4);
    const double y = 1.5 + kRowSpacingM * (i / 4);
    spec.map.leds.push_back(make_led(static_cast<std::uint32_t>(i + 1), (*freqs)[static_cast<std::size_t>(order[i])],
                                     x + 0.1 * (i % 3), y - 0.1 * (i % 2), kPaperCeilingHeightM + 0.02 * (i % 3)));
  }
  spec.write_map = false;
  spec.write_slam = true;
  spec.sensors.odom_speed_scale_error = 0.01;

  TrajectoryBuilder b(Pose2{0.5, 1.5, 0.0, 0.0});
  b.change_speed(kSpeedMps, 1.0).straight(7.6).arc(std::numbers::pi, 0.5 * kRowSpacingM);
  b.straight(7.6).change_speed(0.0, 1.0);
  if (Status s = finish_streaming_scenario(spec, b, kFirstFrameS, *frames); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
