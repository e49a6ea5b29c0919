#pragma once
// A complete description of one simulated run: the building (LED map and
// other ceiling lights), the robot (camera, mount, trajectory, sensors) and
// when frames are taken. Scenario functions build these; the simulation
// (simulation.h) renders and writes them.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "core/pose.h"
#include "sim/frame_renderer.h"
#include "sim/light_source.h"
#include "sim/sensor_streams.h"
#include "sim/trajectory.h"

namespace vlp::sim {

inline constexpr std::size_t kMaxScenarioFrames = 100000;

struct ScenarioSpec {
  std::string name;
  std::string description;
  std::string building = "sim";
  CameraModel camera;  // as written to recording.json
  Mount mount;
  OpticsParams optics;
  LedMap map;          // as written to map.json
  double led_peak_dn = 190.0;
  // The LEDs' glow beyond their outline (sim/led_models.h); nullopt: none.
  std::optional<Halo> led_halo;
  std::map<std::uint32_t, std::vector<OffInterval>> led_outages;  // by LED id
  std::vector<LightSource> interference;  // non-modulated ceiling lights
  Trajectory trajectory;
  std::vector<double> frame_times_s;  // from the trajectory's start, increasing
  SensorNoiseParams sensors;
  bool write_map = true;   // false for calibration surveys
  bool write_slam = false;
  TimeNs start_ns = 1'000'000'000;  // robot clock at the trajectory's start
};

// Checks what the renderer and writer rely on (camera, mount, map, frame
// times inside the trajectory, counts within limits).
Status validate(const ScenarioSpec& spec);

// What a caller may change about a standard scenario.
struct ScenarioOptions {
  std::uint64_t seed = 1;         // scenario randomness (e.g. grid yaws)
  std::optional<int> size;        // frames (grid: 5 per stop); tests make tiny runs
  std::optional<int> width_px;    // sensor size; focal length scales with width,
  std::optional<int> height_px;   // so the field of view stays the same
  std::optional<double> yaw_noise_deg;  // 1-sigma white noise of yaw.csv
};

// Names accepted by make_scenario: grid, moving, interference, fast-id,
// survey, bloom, bulb, moving-lowfreq, grid-harsh.
std::vector<std::string> scenario_names();
Expected<ScenarioSpec> make_scenario(std::string_view name, const ScenarioOptions& options);

// The single-LED paper's stationary experiment: 3 LEDs at 2.73 m over
// 6.8 m x 2.7 m, 13 x 5 stops x 5 frames, one LED fully in view at each stop.
// size = frames (1..325), taken 5 per stop from the first stop on.
Expected<ScenarioSpec> make_grid_scenario(const ScenarioOptions& options);
// A loop under six LEDs at up to 0.8 m/s and 1 rad/s, 30 Hz frames, an LED
// outage, handovers and stretches with no LED in view. size = frames.
Expected<ScenarioSpec> make_moving_scenario(const ScenarioOptions& options);
// Strip lights and plain discs around the LEDs. size = frames.
Expected<ScenarioSpec> make_interference_scenario(const ScenarioOptions& options);
// The calibration paper's Table 1 frequencies at a 29 us line time, driven
// under at 0.5 m/s. size = frames.
Expected<ScenarioSpec> make_fast_id_scenario(const ScenarioOptions& options);
// A calibration survey: 8 LEDs (1.5-5 kHz, 29 us line time), a lawn-mower
// drive, slam.csv with 1.5 cm / 0.5 degree noise, no map.json. size = frames.
Expected<ScenarioSpec> make_survey_scenario(const ScenarioOptions& options);
// The grid's stops under bare LEDs (sim/led_models.h: 13 mm emitters far
// above full scale, 2-5 kHz; the camera's point-spread wing makes their
// halos, which carry the stripes). size = frames.
Expected<ScenarioSpec> make_bloom_scenario(const ScenarioOptions& options);
// The grid's stops under diffused bulbs (15 cm, unsaturated plateau, a
// soft edge and a faint glow). size = frames.
Expected<ScenarioSpec> make_bulb_scenario(const ScenarioOptions& options);
// Issue 12's held-out drive: 1280x1024 (wide lens, distortion) at 25 us, a
// mount turned by 90 degrees, laps at 0.5 m/s beside 6 LEDs at 1500-4545 Hz
// of 0.1-0.15 m. size = frames; width/height scale the sensor (and focal).
Expected<ScenarioSpec> make_moving_lowfreq_scenario(const ScenarioOptions& options);
// The grid under harsh imaging: 3x read noise, PSF 1.8 px, 4x exposure,
// gamma 2.2, 2 % ambient; LED periods of 27, 19 and 13 rows. size = frames.
Expected<ScenarioSpec> make_grid_harsh_scenario(const ScenarioOptions& options);

}  // namespace vlp::sim
