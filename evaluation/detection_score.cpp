#include "evaluation/detection_score.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "core/solver_common.h"

namespace vlp::evaluation {
namespace {

// Only LEDs this close horizontally can be in view of an upward camera
// under a ceiling of ordinary height; keeps large maps cheap to score.
constexpr double kMaxViewDistanceM = 15.0;

struct Projected {
  const Led* led = nullptr;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double diameter_px = 0.0;
  double distance_m = 0.0;  // camera centre to the LED's centre
  bool fully_in_view = false;
};

// Where `led` appears in the frame starting at t_ns: the pose at the LED's
// own row's exposure instant (a fixed point found in a few iterations).
template <typename DarkAt>
std::optional<Projected> project_led(const Led& led, const CameraModel& camera, const Mount& mount,
                                     const TruthTrack& truth, TimeNs t_ns, TimeNs max_outside_ns, double margin_px,
                                     const DarkAt& dark_at) {
  TimeNs t = t_ns;
  std::optional<PredictedObservation> p;
  for (int i = 0; i < 3; ++i) {
    const auto pose = truth.at(t, max_outside_ns);
    if (!pose) return std::nullopt;
    p = predict_observation(camera, mount, *pose, led);
    if (!p) return std::nullopt;
    t = t_ns + s_to_ns(camera.row_mid_exposure_s(std::clamp(p->centre_px.y(), 0.0, double(camera.height_px))));
  }
  Projected out{&led, p->centre_px, p->diameter_px, p->p_cam.norm(), false};
  if (dark_at(led.id, t)) return std::nullopt;
  const double r = 0.5 * p->diameter_px + margin_px;
  out.fully_in_view = p->centre_px.x() - r >= 0.0 && p->centre_px.y() - r >= 0.0 &&
                      p->centre_px.x() + r <= camera.width_px - 1.0 && p->centre_px.y() + r <= camera.height_px - 1.0;
  return out;
}

}  // namespace

DetectionScore score_detections(std::span<const DetectionRow> detections, const LedMap& map,
                                const CameraModel& camera, const Mount& mount, const TruthTrack& truth,
                                std::span<const TimeNs> frame_times, const DetectionScoreOptions& options) {
  DetectionScore score;
  score.truth_available = !truth.empty();
  score.detections = detections.size();

  auto dark_at = [&](std::uint32_t id, TimeNs t) {
    auto it = options.dark_ns.find(id);
    if (it == options.dark_ns.end()) return false;
    for (const auto& [start, end] : it->second)
      if (t >= start && t < end) return true;
    return false;
  };

  std::map<TimeNs, std::vector<const DetectionRow*>> by_frame;
  for (TimeNs t : frame_times) by_frame[t];
  for (const DetectionRow& d : detections) by_frame[d.t_ns].push_back(&d);

  std::map<std::uint32_t, std::vector<double>> errors_by_led;
  std::vector<double> all_errors;
  std::map<std::uint32_t, std::pair<std::size_t, std::size_t>> in_view_by_led;  // (in view, identified)
  std::vector<double> depth_errors_cm;
  auto add_error = [&](const Led& led, double f_hz) {
    const double e = std::abs(f_hz - led.frequency_hz);
    errors_by_led[led.id].push_back(e);
    all_errors.push_back(e);
  };

  for (const auto& [t_ns, rows] : by_frame) {
    for (const DetectionRow* d : rows) {
      if (d->frequency_hz > 0.0) ++score.modulated;
      if (d->led_id) ++score.with_id;
      const bool on_sensor = std::isfinite(d->u_px) && std::isfinite(d->v_px) && d->u_px >= 0.0 &&
                             d->v_px >= 0.0 && d->u_px <= camera.width_px - 1.0 && d->v_px <= camera.height_px - 1.0 &&
                             d->diameter_px > 0.0 && d->diameter_px <= camera.width_px;
      if (!on_sensor) ++score.outside_image;
    }
    std::optional<Pose2> pose = truth.at(t_ns, options.max_truth_outside_ns);
    if (!pose) {
      // No truth here: trust the ids for the frequency error.
      for (const DetectionRow* d : rows) {
        if (!d->led_id || d->frequency_hz <= 0.0) continue;
        if (const Led* led = map.find(*d->led_id)) add_error(*led, d->frequency_hz);
      }
      continue;
    }
    std::vector<Projected> in_view;
    for (const Led& led : map.leds) {
      if (std::hypot(led.position_m.x() - pose->x_m, led.position_m.y() - pose->y_m) > kMaxViewDistanceM) continue;
      auto p = project_led(led, camera, mount, truth, t_ns, options.max_truth_outside_ns, options.full_view_margin_px,
                           dark_at);
      if (p) in_view.push_back(*p);
    }
    std::set<std::uint32_t> identified;
    for (const DetectionRow* d : rows) {
      const Projected* best = nullptr;
      double best_dist = 0.0;
      for (const Projected& p : in_view) {
        const double dist = std::hypot(p.centre_px.x() - d->u_px, p.centre_px.y() - d->v_px);
        if (dist <= options.match_radius_fraction * p.diameter_px && (!best || dist < best_dist)) {
          best = &p;
          best_dist = dist;
        }
      }
      if (best && d->frequency_hz > 0.0) add_error(*best->led, d->frequency_hz);
      if (!d->led_id) continue;
      if (!best) {
        ++score.ids_on_non_leds;
      } else if (*d->led_id == best->led->id) {
        ++score.correct_ids;
        identified.insert(best->led->id);
        if (d->diameter_px > 0.0 && best->diameter_px > 0.0) {
          const double distance_m = best->distance_m;
          depth_errors_cm.push_back(100.0 * distance_m * (best->diameter_px / d->diameter_px - 1.0));
        }
      } else {
        ++score.wrong_ids;
      }
    }
    bool led_fully_in_view = false;
    for (const Projected& p : in_view) {
      if (!p.fully_in_view) continue;
      led_fully_in_view = true;
      ++score.fully_in_view;
      auto& per_led = in_view_by_led[p.led->id];
      ++per_led.first;
      if (identified.count(p.led->id) != 0) {
        ++score.fully_in_view_identified;
        ++per_led.second;
      }
    }
    if (led_fully_in_view) score.frames_with_led_fully_in_view.push_back(t_ns);
  }

  score.abs_frequency_error_hz = summarize(all_errors);
  for (const auto& [id, errors] : errors_by_led) in_view_by_led[id];  // every LED seen or in view
  for (const auto& [id, counts] : in_view_by_led) {
    const Led* led = map.find(id);
    const auto errors = errors_by_led.find(id);
    const ErrorStats stats = errors == errors_by_led.end() ? ErrorStats{} : summarize(errors->second);
    score.per_led.push_back(LedFrequencyScore{id, led ? led->frequency_hz : 0.0, stats, counts.first, counts.second});
  }
  double bias = 0.0;
  std::vector<double> abs_depth;
  for (double e : depth_errors_cm) {
    bias += e;
    abs_depth.push_back(std::abs(e));
  }
  score.abs_depth_error_cm = summarize(abs_depth);
  score.depth_bias_cm = depth_errors_cm.empty() ? 0.0 : bias / static_cast<double>(depth_errors_cm.size());
  return score;
}

}  // namespace vlp::evaluation
