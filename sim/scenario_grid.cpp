// The single-LED paper's stationary experiment (section 3): a robot stops at
// 65 places over the 6.8 m x 2.7 m area under three LEDs at 2.73 m and
// takes 5 frames at each; at every stop one LED is fully in view.

#include <cmath>
#include <numbers>
#include <string>

#include "sim/camera_pose.h"
#include "sim/random.h"
#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kLineTimeS = 20e-6;
constexpr int kStopsX = 13;
constexpr int kStopsY = 5;
constexpr int kFramesPerStop = 5;
constexpr double kFramePeriodS = 0.1;
constexpr double kSettleS = 0.3;        // after arriving, before the first frame
constexpr double kDriveSpeedMps = 0.5;
constexpr double kTurnRateRadps = 1.0;
constexpr double kYawSearchStepRad = 2.0 * std::numbers::pi / 180.0;
// Pixels of dark sensor kept around the LED in view: the blur, the decoder's
// crop margin and a calibration error's shift of a few pixels.
constexpr double kInViewMarginPx = 12.0;
// Stops span the part of the area from which the 50-degree camera can hold an
// LED fully in view (at 2.53 m it sees about 2.4 m x 1.8 m of ceiling).
constexpr double kStopMinX = 0.5, kStopMaxX = 6.3, kStopMinY = 0.75, kStopMaxY = 1.95;

bool some_led_fully_in_view(const CameraModel& camera, const Mount& mount, const LedMap& map, const Pose2& pose) {
  const CameraPose cam = camera_pose_in_map(pose, mount);
  for (const Led& led : map.leds) {
    LightSource disc;
    disc.centre_m = led.position_m;
    disc.diameter_m = led.diameter_m;
    const auto extent = light_image_extent(camera, cam, disc);
    if (extent && fully_in_view(camera, *extent, kInViewMarginPx)) return true;
  }
  return false;
}

}  // namespace

Expected<ScenarioSpec> make_grid_scenario(const ScenarioOptions& options) {
  auto frames = scenario_size(options, kStopsX * kStopsY * kFramesPerStop, kStopsX * kStopsY * kFramesPerStop, "frames");
  if (!frames.ok()) return frames.error();
  auto base = base_scenario(options, "grid",
                            "single-LED paper stationary experiment: 3 LEDs at 2.73 m, 13x5 stops x 5 frames", kLineTimeS);
  if (!base.ok()) return base.error();
  auto freqs = planned_frequencies(3, 1500.0, 5000.0, kLineTimeS);
  if (!freqs.ok()) return freqs.error();
  ScenarioSpec spec = std::move(*base);
  spec.map.leds = {make_led(1, (*freqs)[0], 1.2, 1.35), make_led(2, (*freqs)[1], 3.4, 1.35),
                   make_led(3, (*freqs)[2], 5.6, 1.35)};

  // Serpentine order over the grid, so the robot drives short legs.
  const int stops = (*frames + kFramesPerStop - 1) / kFramesPerStop;
  std::vector<Pose2> stop_poses;
  RandomStream rng(options.seed, RandomStreamId::kScenario);
  for (int j = 0; j < kStopsY && static_cast<int>(stop_poses.size()) < stops; ++j) {
    for (int i = 0; i < kStopsX && static_cast<int>(stop_poses.size()) < stops; ++i) {
      const int col = (j % 2 == 0) ? i : kStopsX - 1 - i;
      Pose2 p;
      p.x_m = kStopMinX + (kStopMaxX - kStopMinX) * col / (kStopsX - 1);
      p.y_m = kStopMinY + (kStopMaxY - kStopMinY) * j / (kStopsY - 1);
      // A random heading, then turned until an LED is fully in view.
      const double start_yaw = rng.uniform(-std::numbers::pi, std::numbers::pi);
      bool found = false;
      for (double turn = 0.0; turn < 2.0 * std::numbers::pi && !found; turn += kYawSearchStepRad) {
        p.yaw_rad = wrap_angle_rad(start_yaw + turn);
        found = some_led_fully_in_view(spec.camera, spec.mount, spec.map, p);
      }
      if (!found)
        return make_error(ErrorCode::kInternal, "grid stop at (" + std::to_string(p.x_m) + ", " +
                                                    std::to_string(p.y_m) + ") m sees no LED fully at any yaw");
      stop_poses.push_back(p);
    }
  }

  TrajectoryBuilder builder(stop_poses.front());
  int remaining = *frames;
  for (std::size_t s = 0; s < stop_poses.size(); ++s) {
    if (s > 0) {
      builder.drive_to(stop_poses[s].x_m, stop_poses[s].y_m, kDriveSpeedMps, kTurnRateRadps);
      builder.turn_to(stop_poses[s].yaw_rad, kTurnRateRadps);
    }
    const double arrived_s = builder.time_s();
    const int here = std::min(remaining, kFramesPerStop);
    for (int k = 0; k < here; ++k) spec.frame_times_s.push_back(arrived_s + kSettleS + k * kFramePeriodS);
    remaining -= here;
    builder.hold(kSettleS + kFramesPerStop * kFramePeriodS + spec.camera.row_mid_exposure_s(spec.camera.height_px));
  }
  auto trajectory = builder.build();
  if (!trajectory.ok()) return trajectory.error();
  spec.trajectory = std::move(*trajectory);
  if (Status s = validate(spec); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
