#include "tools/eval/calibration_draw.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "core/multi_led_solver.h"
#include "core/single_led_solver.h"

namespace vlp::eval {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct Seen {
  LedObservation observation;
  Pose2 base_at_exposure;
};

// Where `led` appears to the rendered camera at frame time t_s: the pose at
// the LED's own row's exposure instant (a fixed point, as the detection
// score finds it).
std::optional<Seen> see(const sim::Trajectory& trajectory, const sim::Calibration& truth, const Led& rendered_led,
                        const Led& written_led, double t_s, const ExplainedErrorOptions& options) {
  double t = t_s;
  std::optional<PredictedObservation> p;
  Pose2 pose;
  for (int i = 0; i < 3; ++i) {
    pose = trajectory.pose_at(t);
    p = predict_observation(truth.camera, truth.mount, pose, rendered_led);
    if (!p) return std::nullopt;
    t = t_s + truth.camera.row_mid_exposure_s(std::clamp(p->centre_px.y(), 0.0, double(truth.camera.height_px)));
  }
  const double r = 0.5 * p->diameter_px + options.full_view_margin_px;
  const CameraModel& c = truth.camera;
  if (p->centre_px.x() - r < 0.0 || p->centre_px.y() - r < 0.0 || p->centre_px.x() + r > c.width_px - 1.0 ||
      p->centre_px.y() + r > c.height_px - 1.0)
    return std::nullopt;
  Seen seen;
  LedObservation& o = seen.observation;
  o.led = written_led;
  o.u_px = p->centre_px.x();
  o.v_px = p->centre_px.y();
  o.diameter_px = p->diameter_px;
  o.centre_sigma_px = options.centre_sigma_px;
  o.diameter_sigma_px = options.diameter_sigma_px;
  o.t_offset_ns = s_to_ns(t - t_s);
  o.frame_to_observation = compose(inverse(trajectory.pose_at(t_s)), pose);
  seen.base_at_exposure = pose;
  return seen;
}

}  // namespace

CalibrationDrawSize describe_draw(const sim::Calibration& written, const sim::Calibration& rendered) {
  CalibrationDrawSize size;
  // perturb_calibration: rendered rotation = small rotation * written one.
  const Eigen::AngleAxisd error(rendered.mount.rotation * written.mount.rotation.transpose());
  const Eigen::Vector3d w = error.angle() * error.axis();
  size.mount_tilt_x_deg = w.x() * kRadToDeg;
  size.mount_tilt_y_deg = w.y() * kRadToDeg;
  size.mount_tilt_deg = std::hypot(w.x(), w.y()) * kRadToDeg;
  size.mount_yaw_deg = w.z() * kRadToDeg;
  const Eigen::Vector3d dt = rendered.mount.translation_m - written.mount.translation_m;
  size.mount_shift_mm = std::hypot(dt.x(), dt.y()) * 1e3;
  double led_sum_m = 0.0;
  std::size_t leds = 0;
  for (const Led& led : written.map.leds) {
    const Led* r = rendered.map.find(led.id);
    if (r == nullptr) continue;
    led_sum_m += std::hypot(r->position_m.x() - led.position_m.x(), r->position_m.y() - led.position_m.y());
    ++leds;
  }
  size.led_shift_mm = leds > 0 ? 1e3 * led_sum_m / static_cast<double>(leds) : 0.0;
  size.focal_length_percent = (rendered.camera.fx_px / written.camera.fx_px - 1.0) * 100.0;
  size.principal_point_px =
      std::hypot(rendered.camera.cx_px - written.camera.cx_px, rendered.camera.cy_px - written.camera.cy_px);
  return size;
}

evaluation::ErrorStats explained_error_cm(const sim::ScenarioSpec& spec, const sim::Calibration& written,
                                          const sim::Calibration& rendered, const ExplainedErrorOptions& options) {
  std::vector<double> errors_cm;
  for (double t_s : spec.frame_times_s) {
    std::vector<Seen> seen;
    for (const Led& led : rendered.map.leds) {
      const Led* stated = written.map.find(led.id);
      if (stated == nullptr) continue;
      if (auto s = see(spec.trajectory, rendered, led, *stated, t_s, options)) seen.push_back(*s);
    }
    if (seen.empty()) continue;
    const Pose2 truth = spec.trajectory.pose_at(t_s);
    Expected<PoseFix> fix = make_error(ErrorCode::kNoSolution, "no LED");
    if (seen.size() >= 2) {
      std::vector<LedObservation> observations;
      for (const Seen& s : seen) observations.push_back(s.observation);
      MultiLedOptions multi;
      multi.floor = options.floor;
      multi.use_diameters = options.use_diameter;
      fix = solve_multi_led(observations, YawMeasurement{truth.yaw_rad, options.yaw_sigma_rad}, written.camera,
                            written.mount, multi);
    }
    if (!fix) {
      SingleLedOptions single;
      single.floor = options.floor;
      single.use_diameter = options.use_diameter;
      const Seen& s = seen.front();
      fix = solve_single_led(s.observation, YawMeasurement{s.base_at_exposure.yaw_rad, options.yaw_sigma_rad},
                             written.camera, written.mount, single);
    }
    if (!fix) continue;
    errors_cm.push_back(100.0 * std::hypot(fix->pose.x_m - truth.x_m, fix->pose.y_m - truth.y_m));
  }
  return evaluation::summarize(errors_cm);
}

evaluation::ErrorStats explained_over_draws_cm(const sim::ScenarioSpec& spec,
                                               const sim::CalibrationErrorParams& params, std::uint64_t first_seed,
                                               int draws, const ExplainedErrorOptions& options) {
  const sim::Calibration written{spec.camera, spec.mount, spec.map};
  std::vector<double> means_cm;
  for (int k = 0; k < draws; ++k) {
    // As sim::Simulation::create draws them.
    sim::RandomStream rng(first_seed + static_cast<std::uint64_t>(k), sim::RandomStreamId::kCalibrationError);
    const sim::Calibration rendered = sim::perturb_calibration(written, params, rng);
    const evaluation::ErrorStats e = explained_error_cm(spec, written, rendered, options);
    if (e.count > 0) means_cm.push_back(e.mean);
  }
  return evaluation::summarize(means_cm);
}

}  // namespace vlp::eval
