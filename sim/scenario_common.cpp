#include "sim/scenario_common.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/frequency_planner.h"

namespace vlp::sim {
namespace {

constexpr int kDefaultHeightPx = 1536;
constexpr double kDefaultFocalPx = 2196.0;
constexpr double kDefaultExposureS = 50e-6;
constexpr int kMinSensorSidePx = 64;
constexpr double kDefaultYawNoiseDeg = 0.3;
// Still time after the last frame's readout, so that interpolating the
// trajectory at that frame never runs off its end.
constexpr double kEndHoldS = 0.1;

}  // namespace

Expected<CameraModel> scenario_camera(const ScenarioOptions& options, double line_time_s) {
  const int w = options.width_px.value_or(kScenarioWidthPx);
  const int h = options.height_px.value_or(kDefaultHeightPx);
  if (w < kMinSensorSidePx || w > kMaxSensorWidthPx || h < kMinSensorSidePx || h > kMaxSensorHeightPx)
    return make_error(ErrorCode::kInvalidArgument, "sensor size " + std::to_string(w) + "x" + std::to_string(h) +
                                                       " outside " + std::to_string(kMinSensorSidePx) + ".." +
                                                       std::to_string(kMaxSensorWidthPx) + " px per side");
  CameraModel cam;
  cam.width_px = w;
  cam.height_px = h;
  cam.fx_px = cam.fy_px = kDefaultFocalPx * static_cast<double>(w) / kScenarioWidthPx;
  cam.cx_px = 0.5 * (w - 1);
  cam.cy_px = 0.5 * (h - 1);
  cam.line_time_s = line_time_s;
  cam.exposure_s = kDefaultExposureS;
  if (Status s = validate(cam); !s.ok()) return s.error();
  return cam;
}

Mount scenario_mount() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.20);
  return m;
}

Expected<std::vector<double>> planned_frequencies(std::size_t count, double min_hz, double max_hz,
                                                  double line_time_s) {
  auto plan = plan_frequencies(count, min_hz, max_hz, line_time_s);
  if (!plan.ok()) return plan.error();
  return plan->frequencies_hz;
}

std::vector<double> frame_clock(double start_s, double end_s, double rate_hz, std::size_t max_frames) {
  std::vector<double> times;
  for (std::size_t k = 0; k < max_frames; ++k) {
    const double t = start_s + static_cast<double>(k) / rate_hz;
    if (t >= end_s) break;
    times.push_back(t);
  }
  return times;
}

Expected<int> scenario_size(const ScenarioOptions& options, int default_size, int max_size, const char* what) {
  const int size = options.size.value_or(default_size);
  if (size < 1 || size > max_size)
    return make_error(ErrorCode::kInvalidArgument, std::string("scenario size ") + std::to_string(size) + " " + what +
                                                       " outside 1.." + std::to_string(max_size));
  return size;
}

Expected<ScenarioSpec> base_scenario(const ScenarioOptions& options, const std::string& name,
                                     const std::string& description, double line_time_s) {
  auto camera = scenario_camera(options, line_time_s);
  if (!camera.ok()) return camera.error();
  ScenarioSpec spec;
  spec.name = name;
  spec.description = description;
  spec.camera = *camera;
  spec.mount = scenario_mount();
  spec.map.building = spec.building;
  spec.sensors.yaw_noise_sigma_rad = options.yaw_noise_deg.value_or(kDefaultYawNoiseDeg) * kDegToRad;
  return spec;
}

Status finish_streaming_scenario(ScenarioSpec& spec, TrajectoryBuilder& builder, double first_frame_s, int frames) {
  const double needed_s = frames_end_s(spec.camera, first_frame_s, frames);
  builder.hold(std::max(0.0, needed_s - builder.time_s()) + kEndHoldS);
  auto trajectory = builder.build();
  if (!trajectory.ok()) return trajectory.error();
  spec.trajectory = std::move(*trajectory);
  spec.frame_times_s =
      frame_clock(first_frame_s, spec.trajectory.duration_s(), kFrameRateHz, static_cast<std::size_t>(frames));
  return validate(spec);
}

}  // namespace vlp::sim

namespace vlp::sim {

Led make_led(std::uint32_t id, double frequency_hz, double x_m, double y_m, double z_m, double diameter_m) {
  Led led;
  led.id = id;
  led.frequency_hz = frequency_hz;
  led.position_m = Eigen::Vector3d(x_m, y_m, z_m);
  led.diameter_m = diameter_m;
  return led;
}

LightSource make_strip_light(double x_m, double y_m, double z_m, double length_m, double width_m,
                             double yaw_rad, double peak_dn) {
  LightSource light;
  light.shape = LightShape::kRectangle;
  light.centre_m = Eigen::Vector3d(x_m, y_m, z_m);
  light.length_m = length_m;
  light.width_m = width_m;
  light.yaw_rad = yaw_rad;
  light.peak_dn = peak_dn;
  return light;
}

LightSource make_disc_light(double x_m, double y_m, double z_m, double diameter_m, double peak_dn) {
  LightSource light;
  light.shape = LightShape::kDisc;
  light.centre_m = Eigen::Vector3d(x_m, y_m, z_m);
  light.diameter_m = diameter_m;
  light.peak_dn = peak_dn;
  return light;
}

double frames_end_s(const CameraModel& camera, double start_s, int frames) {
  return start_s + static_cast<double>(frames) / kFrameRateHz + camera.row_mid_exposure_s(camera.height_px);
}

}  // namespace vlp::sim
