#include "calibration/survey_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <tuple>

#include "calibration/placement.h"
#include "calibration/robust_merge.h"
#include "calibration/spatial_clusters.h"
#include "recording/map_file.h"

namespace vlp::calibration {
namespace {

// Robust-merge floors: positions are never trusted to better than 1 mm,
// heights to 1 mm, diameters to 0.1 mm, frequencies to 0.01 Hz.
constexpr double kMinPositionSigmaM = 1e-3;
constexpr double kMinHeightSigmaM = 1e-3;
constexpr double kMinDiameterSigmaM = 1e-4;
constexpr double kMinFrequencySigmaHz = 1e-2;
// An LED whose placements scatter more than this is flagged for a person.
constexpr double kLargeSpreadM = 0.05;

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string xy(const Eigen::Vector2d& p) { return "(" + fmt(p.x(), 2) + ", " + fmt(p.y(), 2) + ") m"; }

bool is_cut_off(LightKind k) { return k == LightKind::kCutOff || k == LightKind::kTooSmall; }

// One detection placed on the ceiling.
struct Placed {
  std::size_t detection = 0;  // index into the sorted detections
  ViewRay ray;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  // Diameter mode: this detection's LED height; height mode: its LED diameter.
  std::optional<double> estimate;
  double weight = 0.0;
  FrequencySample frequency;
};

Expected<Placed> place(const SurveyDetection& d, const Pose2& pose, const CameraModel& camera, const Mount& mount,
                       const SurveyOptions& o, double height_m) {
  Placed p;
  p.ray = view_ray(camera, mount, pose, d.detection.u_px, d.detection.v_px);
  double depth_m = 0.0;
  if (o.led_diameter_m) {
    auto z = depth_from_disc_size(camera, mount, p.ray, d.detection.diameter_px, *o.led_diameter_m);
    if (!z) return z.error();
    depth_m = *z;
    p.position_m = point_at_depth(p.ray, depth_m);
    if (!(p.position_m.z() > p.ray.origin_m.z())) {
      return make_error(ErrorCode::kNoSolution, "placed below the camera");
    }
    p.estimate = p.position_m.z();
  } else {
    auto c = intersect_ceiling(p.ray, height_m);
    if (!c) return c.error();
    depth_m = c->depth_m;
    p.position_m = c->position_m;
    if (d.detection.diameter_px > 0.0) {
      if (auto dm = disc_diameter_at_depth(camera, mount, p.ray, d.detection.diameter_px, depth_m); dm.ok()) {
        p.estimate = *dm;
      }
    }
  }
  // Horizontal 1-sigma of this placement: SLAM position, SLAM yaw times the
  // lever from base_link, the LED's height off the assumed one times the
  // ray's slope, and the centre's pixel noise at this depth.
  const Eigen::Vector2d lever = p.position_m.head<2>() - Eigen::Vector2d(pose.x_m, pose.y_m);
  const double rise_m = std::max(p.position_m.z() - p.ray.origin_m.z(), 1e-3);
  const double slope = (p.position_m - p.ray.origin_m).head<2>().norm() / rise_m;
  const double centre_m = depth_m * d.detection.centre_sigma_px / camera.fx_px;
  const double variance = o.pose_sigma_m * o.pose_sigma_m + std::pow(o.yaw_sigma_rad * lever.norm(), 2) +
                          std::pow(o.height_sigma_m * slope, 2) + centre_m * centre_m;
  p.weight = std::max(d.detection.confidence, o.min_confidence) / variance;
  p.frequency = FrequencySample{d.detection.frequency_hz, d.detection.frequency_sigma_hz,
                                std::max(d.detection.confidence, o.min_confidence)};
  return p;
}

// One candidate LED: a group of placements of one frequency in one place.
struct Candidate {
  SurveyedLed led;
  std::vector<std::size_t> members;  // indices into the placed vector
  std::vector<bool> inlier;
  std::vector<Eigen::Vector3d> member_positions;  // after re-placing at the merged height
};

Expected<Candidate> merge_group(const std::vector<Placed>& placed, std::vector<std::size_t> members,
                                const SurveyOptions& o) {
  Candidate c;
  c.members = std::move(members);
  const std::size_t n = c.members.size();
  c.member_positions.resize(n);
  for (std::size_t k = 0; k < n; ++k) c.member_positions[k] = placed[c.members[k]].position_m;

  std::vector<double> est, est_w;
  for (std::size_t k : c.members) {
    if (placed[k].estimate) {
      est.push_back(*placed[k].estimate);
      est_w.push_back(placed[k].weight);
    }
  }
  double z_m = o.ceiling_height_m.value_or(0.0);
  double diameter_m = o.led_diameter_m.value_or(0.0);
  if (est.empty()) return make_error(ErrorCode::kNoSolution, "no detection gave a disc size");
  RobustMergeConfig scalar;
  scalar.dimensions = 1;
  if (o.led_diameter_m) {
    // Height from the disc sizes, then every detection re-placed on that
    // height along its own ray: the horizontal position then no longer
    // carries each disc's size noise.
    scalar.min_sigma = kMinHeightSigmaM;
    auto z = robust_merge_scalar(est, est_w, scalar);
    if (!z) return z.error();
    z_m = z->value.x();
    c.led.z_estimated = true;
    c.led.z_spread_m = z->sigma;
    for (std::size_t k = 0; k < n; ++k) {
      if (auto cp = intersect_ceiling(placed[c.members[k]].ray, z_m); cp.ok()) c.member_positions[k] = cp->position_m;
    }
  } else {
    scalar.min_sigma = kMinDiameterSigmaM;
    auto d = robust_merge_scalar(est, est_w, scalar);
    if (!d) return d.error();
    diameter_m = d->value.x();
    c.led.diameter_estimated = true;
  }

  std::vector<WeightedPoint> pts(n);
  for (std::size_t k = 0; k < n; ++k) pts[k] = WeightedPoint{c.member_positions[k], placed[c.members[k]].weight};
  RobustMergeConfig planar;
  planar.dimensions = 2;
  planar.min_sigma = kMinPositionSigmaM;
  auto xy_merge = robust_merge(pts, planar);
  if (!xy_merge) return xy_merge.error();
  c.inlier = xy_merge->inliers;

  // Frequency from the position inliers: a disc that was placed wrongly was
  // probably blurred or partial, and its stripes are suspect too.
  std::vector<double> f, fw;
  for (std::size_t k = 0; k < n; ++k) {
    if (!c.inlier[k]) continue;
    const FrequencySample& s = placed[c.members[k]].frequency;
    const double sigma = kernel_sigma_hz(s, o.peaks);
    f.push_back(s.frequency_hz);
    fw.push_back(s.weight / (sigma * sigma));
  }
  scalar.min_sigma = kMinFrequencySigmaHz;
  auto fm = robust_merge_scalar(f, fw, scalar);
  if (!fm) return fm.error();

  c.led.led.frequency_hz = fm->value.x();
  c.led.led.position_m = Eigen::Vector3d(xy_merge->value.x(), xy_merge->value.y(), z_m);
  c.led.led.diameter_m = diameter_m;
  c.led.detections = n;
  c.led.inliers = xy_merge->inlier_count;
  c.led.spread_m = xy_merge->spread;
  c.led.position_sigma_m = xy_merge->spread / std::sqrt(static_cast<double>(std::max<std::size_t>(1, c.led.inliers)));
  c.led.frequency_spread_hz = fm->sigma;
  c.led.frequency_sigma_hz = fm->sigma / std::sqrt(static_cast<double>(std::max<std::size_t>(1, fm->inlier_count)));
  return c;
}

std::string pct(std::size_t part, std::size_t whole) {
  return whole ? fmt(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + "%" : "0%";
}

}  // namespace

Status validate(const SurveyOptions& o) {
  if (o.ceiling_height_m.has_value() == o.led_diameter_m.has_value()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "give exactly one of the ceiling height and the LED diameter (placement needs one to find "
                      "depth, and estimates the other)");
  }
  if (o.ceiling_height_m && !(std::isfinite(*o.ceiling_height_m) && std::abs(*o.ceiling_height_m) <= kMaxMapCoordinateM))
    return make_error(ErrorCode::kInvalidArgument, "ceiling height " + fmt(*o.ceiling_height_m, 3) + " m is not usable");
  if (o.led_diameter_m && !(*o.led_diameter_m >= kMinLedDiameterM && *o.led_diameter_m <= kMaxLedDiameterM))
    return make_error(ErrorCode::kInvalidArgument, "LED diameter " + fmt(*o.led_diameter_m, 4) + " m outside [" +
                                                       fmt(kMinLedDiameterM, 3) + ", " + fmt(kMaxLedDiameterM, 1) + "]");
  if (o.led_count && (*o.led_count < 1 || *o.led_count > kMaxLedsPerMap))
    return make_error(ErrorCode::kInvalidArgument, "LED count " + std::to_string(*o.led_count) + " outside [1, " +
                                                       std::to_string(kMaxLedsPerMap) + "]");
  if (o.building.empty() || o.building.size() > kMaxBuildingNameBytes)
    return make_error(ErrorCode::kInvalidArgument, "building name '" + o.building + "' must be 1 to " +
                                                       std::to_string(kMaxBuildingNameBytes) + " bytes");
  for (double v : {o.link_distance_m, o.min_led_separation_m, o.pose_sigma_m, o.yaw_sigma_rad, o.height_sigma_m})
    if (!(v > 0.0) || !std::isfinite(v))
      return make_error(ErrorCode::kInvalidArgument, "survey distance and sigma options must be positive (got " +
                                                         fmt(v, 4) + ")");
  if (o.min_led_detections < 1)
    return make_error(ErrorCode::kInvalidArgument, "min_led_detections must be at least 1");
  if (!(o.min_confidence > 0.0 && o.min_confidence <= 1.0))
    return make_error(ErrorCode::kInvalidArgument, "min_confidence " + fmt(o.min_confidence, 3) + " outside (0, 1]");
  return Status::Ok();
}

Expected<SurveyResult> solve_survey(std::span<const SurveyDetection> detections_in, std::size_t frames,
                                    const PoseTrack& track, const CameraModel& camera, const Mount& mount,
                                    const SurveyOptions& options_in) {
  if (Status s = validate(options_in); !s) return s.error();
  if (Status s = validate(camera); !s) return s.error();
  if (Status s = validate(mount); !s) return s.error();
  SurveyOptions o = options_in;
  o.peaks.line_time_s = camera.line_time_s;
  if (Status s = validate(o.peaks); !s) return s.error();
  if (track.empty()) {
    return make_error(ErrorCode::kNotFound,
                      "the survey has no SLAM poses (slam.csv missing or empty): detections cannot be placed");
  }

  // A fixed order, so that the result does not depend on the order in which
  // frames were decoded or streamed.
  std::vector<SurveyDetection> dets(detections_in.begin(), detections_in.end());
  std::sort(dets.begin(), dets.end(), [](const SurveyDetection& a, const SurveyDetection& b) {
    return std::tie(a.exposure_t_ns, a.frame_t_ns, a.detection.u_px, a.detection.v_px, a.detection.frequency_hz) <
           std::tie(b.exposure_t_ns, b.frame_t_ns, b.detection.u_px, b.detection.v_px, b.detection.frequency_hz);
  });

  SurveyResult r;
  r.trajectory = track.poses();
  SurveyCounts& n = r.counts;
  n.frames = frames;
  n.detections = dets.size();
  if (dets.empty()) {
    return make_error(ErrorCode::kNoSolution, "no light was detected in any of the " + std::to_string(frames) +
                                                  " frames: is the camera looking at the ceiling, and the exposure "
                                                  "short enough to see stripes?");
  }
  TimeNs first_mod = 0, last_mod = 0;
  for (const auto& d : dets) {
    if (d.detection.kind == LightKind::kModulated) {
      if (n.modulated == 0) first_mod = d.exposure_t_ns;
      last_mod = d.exposure_t_ns;
      ++n.modulated;
    } else if (is_cut_off(d.detection.kind)) {
      ++n.cut_off;
    } else {
      ++n.unmodulated;
    }
  }
  if (n.modulated == 0) {
    return make_error(ErrorCode::kNoSolution,
                      "none of the " + std::to_string(n.detections) + " lights seen in " + std::to_string(frames) +
                          " frames showed measurable stripes (" + std::to_string(n.cut_off) +
                          " cut off by the image edge or too small, " + std::to_string(n.unmodulated) +
                          " unmodulated): no LED was ever seen as a full disc");
  }

  // 1. Placement of every confident modulated detection with a pose.
  const double height_m = o.ceiling_height_m.value_or(0.0);
  std::vector<Placed> placed;
  for (std::size_t i = 0; i < dets.size(); ++i) {
    const SurveyDetection& d = dets[i];
    if (d.detection.kind != LightKind::kModulated) continue;
    if (d.detection.confidence < o.min_confidence) {
      ++n.low_confidence;
      continue;
    }
    const std::optional<Pose2> pose = track.at(d.exposure_t_ns);
    if (!pose) {
      ++n.without_pose;
      continue;
    }
    auto p = place(d, *pose, camera, mount, o, height_m);
    if (!p) {
      ++n.not_placeable;
      continue;
    }
    p->detection = i;
    placed.push_back(*p);
  }
  n.placed = placed.size();
  if (placed.empty()) {
    if (n.without_pose > 0) {
      return make_error(ErrorCode::kNoSolution,
                        "the SLAM poses (t_ns " + std::to_string(track.first_t_ns()) + " .. " +
                            std::to_string(track.last_t_ns()) + ", " + std::to_string(track.size()) +
                            " poses) cover none of the " + std::to_string(n.modulated) +
                            " LED detections (t_ns " + std::to_string(first_mod) + " .. " +
                            std::to_string(last_mod) + "): are slam.csv and frames.csv on one clock?");
    }
    return make_error(ErrorCode::kNoSolution, "none of the " + std::to_string(n.modulated) +
                                                  " LED detections could be placed on the ceiling (" +
                                                  std::to_string(n.low_confidence) + " low confidence, " +
                                                  std::to_string(n.not_placeable) + " with no ceiling point)");
  }

  // 2. Spectral peaks and membership.
  std::vector<FrequencySample> samples(placed.size());
  for (std::size_t k = 0; k < placed.size(); ++k) samples[k] = placed[k].frequency;
  auto peaks = find_frequency_peaks(samples, o.peaks);
  if (!peaks) return peaks.error();
  r.peaks = *peaks;
  const std::vector<int> peak_of = assign_to_peaks(samples, r.peaks, o.peaks);

  // 3. + 4. Split each peak by place, merge each group.
  std::vector<Candidate> candidates;
  for (std::size_t p = 0; p < r.peaks.size(); ++p) {
    std::vector<std::size_t> members;
    std::vector<Eigen::Vector2d> xy_m;
    for (std::size_t k = 0; k < placed.size(); ++k) {
      if (peak_of[k] != static_cast<int>(p)) continue;
      members.push_back(k);
      xy_m.push_back(placed[k].position_m.head<2>());
    }
    auto labels = cluster_by_distance(xy_m, o.link_distance_m);
    if (!labels) return labels.error();
    const int groups = labels->empty() ? 0 : *std::max_element(labels->begin(), labels->end()) + 1;
    for (int g = 0; g < groups; ++g) {
      std::vector<std::size_t> group;
      for (std::size_t m = 0; m < members.size(); ++m)
        if ((*labels)[m] == g) group.push_back(members[m]);
      if (group.size() < o.min_led_detections) {
        n.unclustered += group.size();
        continue;
      }
      auto c = merge_group(placed, std::move(group), o);
      if (!c) return c.error();
      candidates.push_back(std::move(*c));
    }
  }
  for (int index : peak_of)
    if (index < 0) ++n.frequency_outliers;

  // 5. Ghosts: the stronger of two candidates closer than two discs can hang wins.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.led.inliers > b.led.inliers; });
  std::vector<Candidate> leds;
  for (Candidate& c : candidates) {
    const Candidate* host = nullptr;
    for (const Candidate& a : leds) {
      if ((a.led.led.position_m - c.led.led.position_m).head<2>().norm() < o.min_led_separation_m) {
        host = &a;
        break;
      }
    }
    if (host) {
      n.unclustered += c.members.size();
      r.warnings.push_back(std::to_string(c.members.size()) + " detections at " + fmt(c.led.led.frequency_hz, 1) +
                           " Hz lie on the LED at " + xy(host->led.led.position_m.head<2>()) + " (" +
                           fmt(host->led.led.frequency_hz, 1) + " Hz): taken as mis-decoded, not a separate LED");
      continue;
    }
    leds.push_back(std::move(c));
  }
  if (o.led_count && leds.size() > *o.led_count) {
    for (std::size_t i = *o.led_count; i < leds.size(); ++i) {
      n.unclustered += leds[i].members.size();
      r.warnings.push_back("dropped a candidate LED at " + xy(leds[i].led.led.position_m.head<2>()) + ", " +
                           fmt(leds[i].led.led.frequency_hz, 1) + " Hz, " + std::to_string(leds[i].led.inliers) +
                           " detections: the building has " + std::to_string(*o.led_count) +
                           " LEDs and this is the least supported");
    }
    leds.resize(*o.led_count);
  }

  // Lights seen only cut off, far from every LED found: missing from the map.
  double unseen_height_m = height_m;
  if (o.led_diameter_m && !leds.empty()) {
    std::vector<double> zs;
    for (const auto& c : leds) zs.push_back(c.led.led.position_m.z());
    std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(zs.size() / 2), zs.end());
    unseen_height_m = zs[zs.size() / 2];
  }
  std::vector<Eigen::Vector2d> cut_xy;
  for (const auto& d : dets) {
    if (!is_cut_off(d.detection.kind)) continue;
    const std::optional<Pose2> pose = track.at(d.exposure_t_ns);
    if (!pose) continue;
    const ViewRay ray = view_ray(camera, mount, *pose, d.detection.u_px, d.detection.v_px);
    std::optional<Eigen::Vector3d> at;
    if (o.led_diameter_m && leds.empty()) {
      if (auto z = depth_from_disc_size(camera, mount, ray, d.detection.diameter_px, *o.led_diameter_m); z.ok())
        at = point_at_depth(ray, *z);
    } else if (auto cp = intersect_ceiling(ray, unseen_height_m); cp.ok()) {
      at = cp->position_m;
    }
    if (!at) continue;
    cut_xy.push_back(at->head<2>());
    PlacedDetection pd;
    pd.position_m = *at;
    pd.kind = d.detection.kind;
    r.placements.push_back(pd);
  }
  if (auto labels = cluster_by_distance(cut_xy, o.link_distance_m); labels.ok() && !cut_xy.empty()) {
    const int groups = *std::max_element(labels->begin(), labels->end()) + 1;
    for (int g = 0; g < groups; ++g) {
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      std::size_t count = 0;
      for (std::size_t i = 0; i < cut_xy.size(); ++i)
        if ((*labels)[i] == g) sum += cut_xy[i], ++count;
      if (count < o.min_led_detections) continue;
      const Eigen::Vector2d centre = sum / static_cast<double>(count);
      const bool near_led = std::any_of(leds.begin(), leds.end(), [&](const Candidate& c) {
        return (c.led.led.position_m.head<2>() - centre).norm() < o.link_distance_m + 0.5 * o.min_led_separation_m;
      });
      if (!near_led) r.unseen_lights.push_back(UnseenLight{centre, count});
    }
  }
  std::string unseen_text;
  for (const auto& u : r.unseen_lights) {
    unseen_text += (unseen_text.empty() ? "" : "; ") + std::string("near ") + xy(u.position_m) + " (" +
                   std::to_string(u.detections) + " cut-off views)";
  }
  if (leds.empty()) {
    return make_error(ErrorCode::kNoSolution,
                      "no LED found: " + std::to_string(n.placed) + " placed detections gave " +
                          std::to_string(r.peaks.size()) + " frequency peaks but no group of at least " +
                          std::to_string(o.min_led_detections) + " detections in one place" +
                          (unseen_text.empty() ? std::string() : "; lights seen only cut off: " + unseen_text));
  }
  if (o.led_count && leds.size() < *o.led_count) {
    return make_error(ErrorCode::kNoSolution,
                      "found " + std::to_string(leds.size()) + " of the " + std::to_string(*o.led_count) +
                          " LEDs" +
                          (unseen_text.empty()
                               ? std::string(": the others were never seen as a full, measurable disc")
                               : "; lights seen only cut off by the image edge, never as a full disc: " +
                                     unseen_text + "; drive right under them and survey again"));
  }
  for (const auto& u : r.unseen_lights) {
    r.warnings.push_back("a light near " + xy(u.position_m) + " was seen " + std::to_string(u.detections) +
                         " times, always cut off by the image edge: it is not in the map; drive right under it");
  }

  // Ids by increasing frequency (then x, y): stable across re-surveys of
  // the same installation.
  std::sort(leds.begin(), leds.end(), [](const Candidate& a, const Candidate& b) {
    const Eigen::Vector3d& pa = a.led.led.position_m;
    const Eigen::Vector3d& pb = b.led.led.position_m;
    return std::tie(a.led.led.frequency_hz, pa.x(), pa.y()) < std::tie(b.led.led.frequency_hz, pb.x(), pb.y());
  });
  std::vector<int> led_of(placed.size(), -1);
  std::vector<bool> inlier_of(placed.size(), false);
  std::vector<Eigen::Vector3d> position_of(placed.size());
  for (std::size_t k = 0; k < placed.size(); ++k) position_of[k] = placed[k].position_m;
  r.map.building = o.building;
  for (std::size_t i = 0; i < leds.size(); ++i) {
    Candidate& c = leds[i];
    c.led.led.id = static_cast<std::uint32_t>(i + 1);
    for (std::size_t m = 0; m < c.members.size(); ++m) {
      led_of[c.members[m]] = static_cast<int>(i);
      inlier_of[c.members[m]] = c.inlier[m];
      position_of[c.members[m]] = c.member_positions[m];
    }
    n.used += c.led.inliers;
    r.map.leds.push_back(c.led.led);
    r.leds.push_back(c.led);
    if (c.led.spread_m > kLargeSpreadM) {
      r.warnings.push_back("LED " + std::to_string(c.led.led.id) + " (" + fmt(c.led.led.frequency_hz, 1) +
                           " Hz): its placements scatter " + fmt(100.0 * c.led.spread_m, 1) +
                           " cm; check the SLAM poses around " + xy(c.led.led.position_m.head<2>()));
    }
  }
  for (std::size_t k = 0; k < placed.size(); ++k) {
    PlacedDetection pd;
    pd.position_m = position_of[k];
    pd.kind = LightKind::kModulated;
    pd.frequency_hz = placed[k].frequency.frequency_hz;
    pd.led = led_of[k];
    pd.inlier = inlier_of[k];
    r.placements.push_back(pd);
  }

  if (n.without_pose > 0) {
    r.warnings.push_back(std::to_string(n.without_pose) + " of " + std::to_string(n.modulated) + " LED detections (" +
                         pct(n.without_pose, n.modulated) + ") fall outside the SLAM track (t_ns " +
                         std::to_string(track.first_t_ns()) + " .. " + std::to_string(track.last_t_ns()) +
                         ", gaps over " + fmt(ns_to_s(track.max_gap_ns()), 2) + " s) and were not used");
  }
  if (Status s = validate(r.map, o.validation); !s) {
    return make_error(ErrorCode::kNoSolution, "the surveyed map is not usable: " + s.error().message);
  }
  return r;
}

}  // namespace vlp::calibration
