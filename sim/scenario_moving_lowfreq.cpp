// Issue 12's held-out drive, rebuilt: a 1280x1024 camera with a wide lens
// (fx 1108 px, about 60 x 50 degrees, barrel distortion) at a 25 us line
// time, mounted turned by 90 degrees (the image's rows run along the
// direction of travel) and slightly tilted, driven at up to 0.5 m/s in laps
// beside two rows of three LEDs at 1500-4545 Hz (1665 Hz: 24 rows a
// period, 2000 Hz: 20), 0.1-0.15 m across. The low frequencies give few
// periods across a disc (1.7 to 2.2), which is where identification
// suffered (the decoder asked for two).

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "sim/scenario.h"
#include "sim/scenario_common.h"

namespace vlp::sim {
namespace {

constexpr double kLineTimeS = 25e-6;
constexpr double kExposureS = 40e-6;
constexpr int kWidthPx = 1280, kHeightPx = 1024;
constexpr double kFocalPx = 1108.0;
constexpr double kSpeedMps = 0.5;
constexpr double kRampS = 1.5;
constexpr double kFirstFrameS = 0.5;
// Laps of two straights beside the two rows of LEDs (0.3-0.45 m off them,
// so the LEDs cross the image away from its middle column, where the lens
// shrinks them) joined by half circles.
constexpr double kLapStartX = 1.0, kLapEndX = 8.6, kRowY0 = 1.4, kRowY1 = 4.6;

// About base_link z by 90 degrees (image x to the robot's left), then a
// few tenths of a degree of tilt, as a real bracket has.
Mount turned_mount() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.12, -0.03, 0.31);
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(0.4 * kDegToRad, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(-0.3 * kDegToRad, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  m.rotation = tilt * yaw;
  return m;
}

}  // namespace

Expected<ScenarioSpec> make_moving_lowfreq_scenario(const ScenarioOptions& options) {
  auto frames = scenario_size(options, 1500, static_cast<int>(kMaxScenarioFrames), "frames");
  if (!frames.ok()) return frames.error();
  ScenarioOptions sized = options;
  sized.width_px = options.width_px.value_or(kWidthPx);
  sized.height_px = options.height_px.value_or(kHeightPx);
  auto base = base_scenario(sized, "moving-lowfreq",
                            "1280x1024 at 25 us, laps at 0.5 m/s beside 6 LEDs at 1500-4545 Hz (0.1-0.15 m), turned mount",
                            kLineTimeS);
  if (!base.ok()) return base.error();
  ScenarioSpec spec = std::move(*base);
  // This lens, not the standard one: the focal length scales with the width.
  const double scale = static_cast<double>(spec.camera.width_px) / kWidthPx;
  spec.camera.fx_px = spec.camera.fy_px = kFocalPx * scale;
  spec.camera.distortion = {-0.118, 0.092, -0.00031, 0.00047, -0.021};
  spec.camera.exposure_s = kExposureS;
  spec.mount = turned_mount();
  // The low frequencies on the small discs: about 2 periods across them
  // overhead and 1.7 at the view's edge (1500 Hz: 26.7 rows on 0.12 m,
  // 1665 Hz: 24 rows on 0.12 m, 2000 Hz: 20 rows on 0.1 m; 53, 53 and 44 px
  // overhead), the fewest a decoder must still read.
  spec.map.leds = {
      make_led(1, 1500.0, 1.70, 1.80, 2.80, 0.12), make_led(2, 3571.4, 5.02, 1.72, 2.81, 0.15),
      make_led(3, 1665.0, 8.31, 1.88, 2.79, 0.12), make_led(4, 2941.2, 1.62, 4.22, 2.80, 0.15),
      make_led(5, 4545.5, 5.08, 4.31, 2.82, 0.10), make_led(6, 2000.0, 8.40, 4.14, 2.80, 0.10),
  };
  spec.sensors.yaw_bias_walk_rad_per_sqrt_s = 0.0005;
  spec.sensors.odom_speed_scale_error = 0.01;
  spec.sensors.odom_yaw_rate_scale_error = 0.005;
  spec.sensors.odom_yaw_rate_bias_radps = 0.002;
  if (Status s = validate(spec.camera); !s.ok()) return s.error();

  const double needed_s = frames_end_s(spec.camera, kFirstFrameS, *frames);
  const double turn_radius_m = 0.5 * (kRowY1 - kRowY0);
  const double straight_m = kLapEndX - kLapStartX;
  TrajectoryBuilder b(Pose2{kLapStartX, kRowY0, 0.0, 0.0});
  b.change_speed(kSpeedMps, kRampS);
  // The ramp covered half its duration's distance of the first straight.
  double first_m = straight_m - 0.5 * kSpeedMps * kRampS;
  while (b.time_s() + kRampS < needed_s) {
    b.straight(first_m).arc(std::numbers::pi, turn_radius_m);
    b.straight(straight_m).arc(std::numbers::pi, turn_radius_m);
    first_m = straight_m;
  }
  b.change_speed(0.0, kRampS);
  if (Status s = finish_streaming_scenario(spec, b, kFirstFrameS, *frames); !s.ok()) return s.error();
  return spec;
}

}  // namespace vlp::sim
