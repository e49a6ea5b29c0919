#include "tools/eval/photo_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/solver_common.h"
#include "recording/recording_csv.h"
#include "recording/recording_reader.h"
#include "recording/recording_writer.h"

namespace vlp::eval {
namespace {

constexpr TimeNs kFrameTimeNs = 1'000'000'000;
// yaw.csv brackets the frame's readout (0.09 s) on both sides.
constexpr TimeNs kYawBeforeNs = 500'000'000;
constexpr TimeNs kYawAfterNs = 1'500'000'000;
// A halo reaches about this far from its LED's centre at full resolution
// (50-60 px measured on the test rig's photos): "fully in view" keeps it
// that far inside the sensor.
constexpr double kInViewMarginPx = 64.0;
// The test rig's centre LED sits at the centroid of the others.
constexpr double kRingMinRadiusM = 0.05;

double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

// The photo as sensor rows: portrait files were turned by the phone; the
// rolling shutter's rows run along the long side.
Expected<GrayImage> load_photo(const std::filesystem::path& path) {
  cv::Mat gray;
  try {
    gray = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kParseError, path.string() + ": " + e.what());
  }
  if (gray.empty()) return make_error(ErrorCode::kParseError, path.string() + ": not a readable image");
  if (gray.cols < gray.rows) cv::rotate(gray, gray, cv::ROTATE_90_COUNTERCLOCKWISE);
  if (gray.cols != kLumiaWidthPx || gray.rows != kLumiaHeightPx)
    return make_error(ErrorCode::kInvalidArgument, path.string() + ": " + std::to_string(gray.cols) + "x" +
                                                       std::to_string(gray.rows) + ", not the Lumia 1020's " +
                                                       std::to_string(kLumiaWidthPx) + "x" +
                                                       std::to_string(kLumiaHeightPx));
  GrayImage image(gray.cols, gray.rows);
  for (int y = 0; y < gray.rows; ++y) std::copy_n(gray.ptr<std::uint8_t>(y), gray.cols, image.row(y));
  return image;
}

std::vector<YawRow> yaw_rows(double yaw_rad) {
  return {YawRow{kYawBeforeNs, yaw_rad, YawSource::kImu}, YawRow{kYawAfterNs, yaw_rad, YawSource::kImu}};
}

struct YawFit {
  double yaw_rad = 0.0;
  double rms_px = 0.0;
};

// b_i - mean(b) = k R(yaw) (a_i - mean(a)): image offsets a (px from the
// principal point; for an upward camera with the identity mount they point
// along base_link's x and y) against the LEDs' map offsets b.
std::optional<YawFit> fit_yaw(const std::vector<PhotoLed>& leds, const LedMap& map, const CameraModel& camera) {
  std::vector<Eigen::Vector2d> a, b;
  for (const PhotoLed& l : leds) {
    const Led* m = map.find(l.led_id);
    if (m == nullptr) continue;
    a.emplace_back(l.u_px - camera.cx_px, l.v_px - camera.cy_px);
    b.emplace_back(m->position_m.x(), m->position_m.y());
  }
  if (a.size() < 2) return std::nullopt;
  Eigen::Vector2d ma = Eigen::Vector2d::Zero(), mb = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(b.size());
  double dot = 0.0, cross = 0.0, aa = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector2d p = a[i] - ma, q = b[i] - mb;
    dot += p.dot(q);
    cross += p.x() * q.y() - p.y() * q.x();
    aa += p.squaredNorm();
  }
  if (!(aa > 0.0)) return std::nullopt;
  YawFit fit;
  fit.yaw_rad = std::atan2(cross, dot);
  const double k = std::hypot(dot, cross) / aa;  // metres per pixel
  if (!(k > 0.0)) return std::nullopt;
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(fit.yaw_rad).toRotationMatrix();
  double ss = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) ss += ((r * (a[i] - ma)) * k - (b[i] - mb)).squaredNorm();
  fit.rms_px = std::sqrt(ss / static_cast<double>(a.size())) / k;
  return fit;
}

// How many identified LEDs sit out of the map's order: an upward view of
// LEDs on one ceiling plane, tilted or not, keeps their order around their
// centre (a perspective map of a plane seen from one side preserves its
// orientation), so the ids sorted by angle in the image must go round as
// in the map. 0 for fewer than three LEDs. Needs no pose.
std::size_t out_of_order(const std::vector<PhotoLed>& leds, const LedMap& map) {
  if (leds.size() < 3) return 0;
  Eigen::Vector2d mi = Eigen::Vector2d::Zero(), mm = Eigen::Vector2d::Zero();
  for (const PhotoLed& l : leds) {
    mi += Eigen::Vector2d(l.u_px, l.v_px);
    mm += map.find(l.led_id)->position_m.head<2>();
  }
  mi /= static_cast<double>(leds.size());
  mm /= static_cast<double>(leds.size());
  auto order = [&](bool image) {
    std::vector<std::pair<double, std::uint32_t>> by_angle;
    for (const PhotoLed& l : leds) {
      const Eigen::Vector2d d = image ? Eigen::Vector2d(l.u_px, l.v_px) - mi
                                      : Eigen::Vector2d(map.find(l.led_id)->position_m.head<2>() - mm);
      by_angle.emplace_back(std::atan2(d.y(), d.x()), l.led_id);
    }
    std::sort(by_angle.begin(), by_angle.end());
    std::vector<std::uint32_t> ids;
    for (const auto& [angle, id] : by_angle) ids.push_back(id);
    return ids;
  };
  const std::vector<std::uint32_t> in_image = order(true), in_map = order(false);
  // Best cyclic alignment; an LED near the centroid has no reliable angle,
  // so the count is of positions that disagree at the best shift.
  std::size_t best = in_image.size();
  for (std::size_t shift = 0; shift < in_map.size(); ++shift) {
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < in_image.size(); ++i)
      if (in_image[i] != in_map[(i + shift) % in_map.size()]) ++wrong;
    best = std::min(best, wrong);
  }
  return best;
}

std::optional<PhotoLed> to_photo_led(const DetectionRow& d, const LedMap& map) {
  if (!d.led_id) return std::nullopt;
  const Led* m = map.find(*d.led_id);
  if (m == nullptr) return std::nullopt;
  return PhotoLed{*d.led_id, m->frequency_hz, d.frequency_hz, d.u_px, d.v_px, d.diameter_px, std::nullopt};
}

Status write_photo_recording(const std::filesystem::path& dir, const GrayImage& image, const PhotoRoom& room,
                             const PhotoSample& sample) {
  RecordingMeta meta;
  meta.building = room.map.building;
  meta.camera = lumia_1020_camera();
  // Phone flat, camera up: image x along base_link x (identity mount).
  meta.extra["luxapose"] = {{"photo", sample.file}, {"room", room.name}, {"notes", sample.notes}};
  RecordingWriterOptions writer_options;
  writer_options.overwrite = true;
  auto writer = RecordingWriter::create(dir, meta, room.map, writer_options);
  if (!writer) return writer.error();
  if (Status s = writer->write_frame(kFrameTimeNs, image.view()); !s) return s;
  for (const YawRow& y : yaw_rows(0.0))
    if (Status s = writer->append_yaw(y); !s) return s;
  // No truth.csv: the photos give a position at most, never a yaw; the
  // position error is computed by run_photo_eval.
  return writer->close();
}

}  // namespace

Expected<std::vector<PhotoResult>> run_photo_eval(const PhotoEvalOptions& options) {
  if (options.workdir.empty()) return make_error(ErrorCode::kInvalidArgument, "photos: no work folder");
  if (!(options.identifier_tolerance_hz > 0.0))
    return make_error(ErrorCode::kInvalidArgument,
                      "photos: identifier tolerance " + std::to_string(options.identifier_tolerance_hz) + " Hz");
  const std::vector<PhotoRoom> rooms = photo_rooms();
  const CameraModel camera = lumia_1020_camera();
  std::vector<PhotoResult> results;
  for (const PhotoSample& sample : photo_samples()) {
    PhotoResult r;
    r.sample = sample;
    const PhotoRoom* room = find_photo_room(rooms, sample.room);
    const std::filesystem::path path = options.photos_dir / sample.file;
    if (room == nullptr) {
      r.error = "unknown room " + sample.room;
      results.push_back(std::move(r));
      continue;
    }
    if (!std::filesystem::is_regular_file(path)) {
      r.error = "missing: " + path.string();
      results.push_back(std::move(r));
      continue;
    }
    auto image = load_photo(path);
    if (!image) {
      r.error = image.error().message;
      results.push_back(std::move(r));
      continue;
    }
    r.recording_dir = options.workdir / path.stem();
    if (Status s = write_photo_recording(r.recording_dir, *image, *room, sample); !s) return s.error();
    auto recording = read_recording(r.recording_dir);
    if (!recording) return recording.error();

    replay::ReplayOptions replay_options = options.replay;
    replay_options.decoder.assembly.identifier.tolerance_hz = options.identifier_tolerance_hz;
    replay_options.decoder.assembly.identifier.max_tolerance_hz = options.identifier_tolerance_hz;
    replay_options.use_floor = room->floor_z_m.has_value();
    replay_options.floor_z_m = room->floor_z_m.value_or(0.0);
    const auto started = std::chrono::steady_clock::now();
    auto first = replay::replay_recording(*recording, replay_options);
    if (!first) return first.error();
    std::vector<PhotoLed> leds;
    for (const DetectionRow& d : first->detections)
      if (auto l = to_photo_led(d, room->map)) leds.push_back(*l);
    const std::optional<YawFit> yaw = fit_yaw(leds, room->map, camera);
    replay::ReplayResult replayed = std::move(*first);
    if (yaw) {
      r.yaw_deg = deg(yaw->yaw_rad);
      r.yaw_fit_rms_px = yaw->rms_px;
      recording->yaw = yaw_rows(yaw->yaw_rad);
      if (Status s = write_yaw_csv(r.recording_dir / "yaw.csv", recording->yaw); !s) return s.error();
      auto second = replay::replay_recording(*recording, replay_options);
      if (!second) return second.error();
      replayed = std::move(*second);
    }
    r.replay_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

    r.lights = replayed.detections.size();
    for (const DetectionRow& d : replayed.detections) {
      if (d.frequency_hz > 0.0) ++r.modulated;
      if (auto l = to_photo_led(d, room->map)) r.identified.push_back(*l);
    }
    for (const PositionRow& p : replayed.positions)
      if (p.source == PositionSource::kVlp) r.fix = p;

    // The pose the LEDs are checked against: truth where known, else the fix.
    std::optional<Pose2> reference;
    if (sample.truth_xy_m && r.yaw_deg)
      reference = Pose2{sample.truth_xy_m->x(), sample.truth_xy_m->y(), room->floor_z_m.value_or(0.0),
                        yaw->yaw_rad};
    else if (r.fix)
      reference = Pose2{r.fix->x_m, r.fix->y_m, r.fix->z_m, r.fix->yaw_rad};
    if (reference) {
      std::size_t in_view = 0;
      for (const Led& led : room->map.leds) {
        const auto seen = predict_observation(camera, Mount{}, *reference, led);
        if (!seen) continue;
        const Eigen::Vector2d c = seen->centre_px;
        if (c.x() >= kInViewMarginPx && c.y() >= kInViewMarginPx && c.x() <= camera.width_px - 1 - kInViewMarginPx &&
            c.y() <= camera.height_px - 1 - kInViewMarginPx)
          ++in_view;
      }
      r.leds_in_view = in_view;
      for (PhotoLed& l : r.identified) {
        const Led* m = room->map.find(l.led_id);
        const auto seen = predict_observation(camera, Mount{}, *reference, *m);
        if (!seen) continue;
        l.reprojection_px = (seen->centre_px - Eigen::Vector2d(l.u_px, l.v_px)).norm();
      }
    }
    // The LEDs away from the centroid (a centre LED has no angle to speak of).
    std::vector<PhotoLed> ring;
    for (const PhotoLed& l : r.identified) {
      const Led* m = room->map.find(l.led_id);
      if (m->position_m.head<2>().norm() > kRingMinRadiusM || room->name != "test_rig") ring.push_back(l);
    }
    r.wrong_ids = out_of_order(ring, room->map);
    if (sample.truth_xy_m && r.fix)
      r.position_error_cm = 100.0 * std::hypot(r.fix->x_m - sample.truth_xy_m->x(), r.fix->y_m - sample.truth_xy_m->y());
    results.push_back(std::move(r));
  }
  return results;
}

std::string format_photo_table(const std::vector<PhotoResult>& results) {
  std::string out =
      "| photo | room | LEDs in view | lights | identified | wrong | frequency error (decoded vs nominal) | yaw deg "
      "(fit rms px) | fix x, y, z m | position error cm |\n|---|---|---|---|---|---|---|---|---|---|\n";
  char line[1024];
  for (const PhotoResult& r : results) {
    const std::string name = std::filesystem::path(r.sample.file).filename().string();
    if (!r.error.empty()) {
      std::snprintf(line, sizeof(line), "| %s | %s | not evaluated: %s |\n", name.c_str(), r.sample.room.c_str(),
                    r.error.c_str());
      out += line;
      continue;
    }
    std::string freq;
    std::vector<PhotoLed> sorted = r.identified;
    std::sort(sorted.begin(), sorted.end(), [](const PhotoLed& a, const PhotoLed& b) { return a.nominal_hz < b.nominal_hz; });
    for (const PhotoLed& l : sorted) {
      char f[96];
      std::snprintf(f, sizeof(f), "%s%.0f: %.1f (%+.2f %%)", freq.empty() ? "" : "; ", l.nominal_hz, l.decoded_hz,
                    100.0 * (l.decoded_hz - l.nominal_hz) / l.nominal_hz);
      freq += f;
    }
    char yaw[64] = "-";
    if (r.yaw_deg) std::snprintf(yaw, sizeof(yaw), "%.2f (%.1f)", *r.yaw_deg, *r.yaw_fit_rms_px);
    char fix[96] = "no fix";
    if (r.fix) std::snprintf(fix, sizeof(fix), "%.3f, %.3f, %.3f", r.fix->x_m, r.fix->y_m, r.fix->z_m);
    char err[160];
    if (r.position_error_cm)
      std::snprintf(err, sizeof(err), "**%.2f** (Luxapose %.1f)", *r.position_error_cm,
                    r.sample.luxapose_error_cm.value_or(0.0));
    else
      std::snprintf(err, sizeof(err), "n/a (%s)", r.sample.notes.c_str());
    const std::string in_view = r.leds_in_view ? std::to_string(*r.leds_in_view) : "?";
    std::snprintf(line, sizeof(line), "| %s | %s | %s | %zu | %zu | %zu | %s | %s | %s | %s |\n", name.c_str(),
                  r.sample.room.c_str(), in_view.c_str(), r.lights, r.identified.size(), r.wrong_ids, freq.c_str(), yaw,
                  fix, err);
    out += line;
  }
  return out;
}

PhotoTargets check_photo_targets(const std::vector<PhotoResult>& results) {
  PhotoTargets t;
  t.all_identified = !results.empty();
  t.no_wrong_ids = !results.empty();
  for (const PhotoResult& r : results) {
    const bool evaluated = r.error.empty() && r.leds_in_view;
    t.all_identified = t.all_identified && evaluated && r.identified.size() >= *r.leds_in_view;
    t.no_wrong_ids = t.no_wrong_ids && r.error.empty() && r.wrong_ids == 0;
    if (r.sample.luxapose_error_cm)
      t.position_within_luxapose = r.position_error_cm && *r.position_error_cm <= *r.sample.luxapose_error_cm;
  }
  return t;
}

}  // namespace vlp::eval
