#include "calibration/survey_picture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vlp::calibration {
namespace {

// Tableau 10, as BGR.
const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
                               {75, 86, 140},  {194, 119, 227}, {34, 189, 188}, {207, 190, 23}, {127, 127, 127}};
const cv::Scalar kWhite{255, 255, 255}, kBlack{0, 0, 0}, kGrid{228, 228, 228}, kGridText{150, 150, 150},
    kTrajectory{140, 140, 140}, kOutlier{170, 170, 170}, kCutOff{80, 170, 255}, kReference{30, 140, 30},
    kUnseen{30, 30, 220};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kMaxHeightPx = 8000;

cv::Scalar colour_of(int led) { return kPalette[static_cast<std::size_t>(led) % std::size(kPalette)]; }

std::string fmt(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

struct Canvas {
  double x_min = 0, y_max = 0, scale = 1;  // px per metre
  int top_px = 0;                          // rows above the map (title)
  cv::Point at(double x_m, double y_m) const {
    return {static_cast<int>(std::lround((x_m - x_min) * scale)),
            top_px + static_cast<int>(std::lround((y_max - y_m) * scale))};
  }
  cv::Point at(const Eigen::Vector3d& p) const { return at(p.x(), p.y()); }
};

void text(cv::Mat& img, const std::string& s, cv::Point p, double size, const cv::Scalar& c, int thickness = 1) {
  // A white halo keeps labels readable over dots and lines.
  cv::putText(img, s, p, kFont, size, kWhite, thickness + 3, cv::LINE_AA);
  cv::putText(img, s, p, kFont, size, c, thickness, cv::LINE_AA);
}

void cross(cv::Mat& img, cv::Point p, int r, const cv::Scalar& c, int thickness) {
  cv::line(img, p + cv::Point(-r, -r), p + cv::Point(r, r), c, thickness, cv::LINE_AA);
  cv::line(img, p + cv::Point(-r, r), p + cv::Point(r, -r), c, thickness, cv::LINE_AA);
}

}  // namespace

Status write_survey_picture(const std::filesystem::path& path, const SurveyResult& r, const LedMap* reference,
                            const MapComparison* comparison, const PictureOptions& o) {
  if (o.width_px < kMinPictureWidthPx || o.width_px > kMaxPictureWidthPx) {
    return make_error(ErrorCode::kInvalidArgument, "picture width " + std::to_string(o.width_px) + " px outside [" +
                                                       std::to_string(kMinPictureWidthPx) + ", " +
                                                       std::to_string(kMaxPictureWidthPx) + "]");
  }
  if ((reference == nullptr) != (comparison == nullptr)) {
    return make_error(ErrorCode::kInvalidArgument, "picture: a reference map needs its comparison");
  }
  // The reference in the survey's frame: the inverse of the alignment.
  std::vector<Eigen::Vector3d> ref_in_survey;
  if (reference) {
    const Eigen::Matrix3d rt = comparison->survey_to_reference.rotation.transpose();
    for (const Led& l : reference->leds)
      ref_in_survey.push_back(rt * (l.position_m - comparison->survey_to_reference.translation_m));
  }

  Eigen::AlignedBox2d box;
  for (const auto& p : r.trajectory) box.extend(Eigen::Vector2d(p.pose.x_m, p.pose.y_m));
  for (const auto& l : r.leds) box.extend(l.led.position_m.head<2>());
  for (const auto& p : ref_in_survey) box.extend(p.head<2>());
  for (const auto& u : r.unseen_lights) box.extend(u.position_m);
  for (const auto& p : r.placements)
    if (p.inlier) box.extend(p.position_m.head<2>());
  if (box.isEmpty()) return make_error(ErrorCode::kInvalidArgument, "picture: nothing to draw");
  box.min() -= Eigen::Vector2d::Constant(o.margin_m);
  box.max() += Eigen::Vector2d::Constant(o.margin_m);

  Canvas cv_map;
  cv_map.x_min = box.min().x();
  cv_map.y_max = box.max().y();
  cv_map.scale = o.width_px / box.sizes().x();
  const int title_px = 70;
  cv_map.top_px = title_px;
  int map_height_px = static_cast<int>(std::ceil(box.sizes().y() * cv_map.scale));
  if (map_height_px > kMaxHeightPx) {
    return make_error(ErrorCode::kInvalidArgument, "picture: the surveyed area is too narrow and long to draw (" +
                                                       std::to_string(map_height_px) + " px high)");
  }
  map_height_px = std::max(map_height_px, 200);
  cv::Mat img(title_px + map_height_px, o.width_px, CV_8UC3, kWhite);

  // 1 m grid with labels on the left and bottom edges.
  for (double x = std::ceil(box.min().x()); x <= box.max().x(); x += 1.0) {
    const cv::Point a = cv_map.at(x, box.max().y()), b = cv_map.at(x, box.min().y());
    cv::line(img, a, b, kGrid, 1);
    text(img, fmt(x + 0.0, 0), b + cv::Point(3, -6), 0.4, kGridText);  // + 0.0: no "-0"
  }
  for (double y = std::ceil(box.min().y()); y <= box.max().y(); y += 1.0) {
    const cv::Point a = cv_map.at(box.min().x(), y), b = cv_map.at(box.max().x(), y);
    cv::line(img, a, b, kGrid, 1);
    text(img, fmt(y + 0.0, 0), a + cv::Point(4, -4), 0.4, kGridText);
  }

  std::vector<cv::Point> track;
  for (const auto& p : r.trajectory) track.push_back(cv_map.at(p.pose.x_m, p.pose.y_m));
  if (track.size() >= 2) cv::polylines(img, track, false, kTrajectory, 1, cv::LINE_AA);
  if (!track.empty()) {
    cv::circle(img, track.front(), 6, kTrajectory, 2, cv::LINE_AA);
    text(img, "start", track.front() + cv::Point(8, 18), 0.45, kTrajectory);
  }

  // Placements: outliers and cut-off views first, so LED members draw on top.
  for (const auto& p : r.placements) {
    const cv::Point q = cv_map.at(p.position_m);
    if (p.kind != LightKind::kModulated) {
      cv::circle(img, q, 2, kCutOff, cv::FILLED, cv::LINE_AA);
    } else if (!p.inlier) {
      cross(img, q, 3, kOutlier, 1);
    }
  }
  for (const auto& p : r.placements)
    if (p.kind == LightKind::kModulated && p.inlier) cv::circle(img, cv_map.at(p.position_m), 2, colour_of(p.led), cv::FILLED, cv::LINE_AA);

  if (reference) {
    for (const LedMatch& m : comparison->matches) {
      const auto s = std::find_if(r.leds.begin(), r.leds.end(), [&](const SurveyedLed& l) { return l.led.id == m.survey_id; });
      for (std::size_t i = 0; i < reference->leds.size(); ++i)
        if (reference->leds[i].id == m.reference_id && s != r.leds.end())
          cv::line(img, cv_map.at(ref_in_survey[i]), cv_map.at(s->led.position_m), kReference, 1, cv::LINE_AA);
    }
    for (std::size_t i = 0; i < reference->leds.size(); ++i) {
      const cv::Point q = cv_map.at(ref_in_survey[i]);
      const int h = std::max(7, static_cast<int>(0.5 * reference->leds[i].diameter_m * cv_map.scale));
      cv::rectangle(img, q - cv::Point(h, h), q + cv::Point(h, h), kReference, 2, cv::LINE_AA);
      // Below the LED, under the survey's own labels: the trajectory runs
      // through the LEDs horizontally, labels keep clear of it vertically.
      text(img, "ref " + std::to_string(reference->leds[i].id) + ": " + fmt(reference->leds[i].frequency_hz, 1) + " Hz",
           q + cv::Point(h + 2, h + 34), 0.42, kReference);
    }
  }
  for (std::size_t i = 0; i < r.leds.size(); ++i) {
    const Led& l = r.leds[i].led;
    const cv::Point q = cv_map.at(l.position_m);
    const int radius = std::max(6, static_cast<int>(std::lround(0.5 * l.diameter_m * cv_map.scale)));
    cv::circle(img, q, radius, kBlack, 2, cv::LINE_AA);
    cross(img, q, 4, kBlack, 1);
    text(img, "#" + std::to_string(l.id) + "  " + fmt(l.frequency_hz, 1) + " Hz", q + cv::Point(radius + 4, -radius - 2),
         0.55, colour_of(static_cast<int>(i)), 2);
    text(img, std::to_string(r.leds[i].inliers) + " det, spread " + fmt(100.0 * r.leds[i].spread_m, 1) + " cm",
         q + cv::Point(radius + 2, radius + 16), 0.42, kBlack);
  }
  for (const auto& u : r.unseen_lights) {
    const cv::Point q = cv_map.at(u.position_m.x(), u.position_m.y());
    cv::circle(img, q, 12, kUnseen, 2, cv::LINE_AA);
    text(img, "? only cut off (" + std::to_string(u.detections) + ")", q + cv::Point(15, 5), 0.5, kUnseen, 1);
  }

  // Title, legend and scale bar.
  text(img,
       "vlp survey" + (r.map.building.empty() ? std::string() : " of '" + r.map.building + "'") + ": " +
           std::to_string(r.leds.size()) + " LEDs from " + std::to_string(r.counts.used) + " of " +
           std::to_string(r.counts.detections) + " detections in " + std::to_string(r.counts.frames) + " frames",
       {12, 28}, 0.7, kBlack, 2);
  int lx = 12;
  const int ly = 56;
  auto legend = [&](const std::string& label, auto draw) {
    draw(cv::Point(lx + 6, ly - 5));
    text(img, label, {lx + 18, ly}, 0.45, kBlack);
    int base = 0;
    lx += 30 + cv::getTextSize(label, kFont, 0.45, 1, &base).width;
  };
  legend("trajectory", [&](cv::Point p) { cv::line(img, p - cv::Point(6, 0), p + cv::Point(6, 0), kTrajectory, 2); });
  legend("detection (colour = LED)", [&](cv::Point p) {
    cv::circle(img, p - cv::Point(3, 0), 2, kPalette[0], cv::FILLED);
    cv::circle(img, p + cv::Point(3, 0), 2, kPalette[1], cv::FILLED);
  });
  legend("outlier", [&](cv::Point p) { cross(img, p, 3, kOutlier, 1); });
  legend("cut-off view", [&](cv::Point p) { cv::circle(img, p, 2, kCutOff, cv::FILLED); });
  legend("merged LED", [&](cv::Point p) { cv::circle(img, p, 5, kBlack, 2, cv::LINE_AA); });
  if (reference) legend("reference LED (aligned)", [&](cv::Point p) {
      cv::rectangle(img, p - cv::Point(5, 5), p + cv::Point(5, 5), kReference, 2);
    });
  const cv::Point bar = cv_map.at(box.max().x() - o.margin_m - 1.0, box.min().y() + 0.25 * o.margin_m);
  cv::line(img, bar, bar + cv::Point(static_cast<int>(cv_map.scale), 0), kBlack, 3);
  text(img, "1 m", bar + cv::Point(static_cast<int>(cv_map.scale / 2) - 12, -8), 0.5, kBlack);

  try {
    if (!cv::imwrite(path.string(), img)) {
      return make_error(ErrorCode::kIoError, path.string() + ": cannot write the survey picture");
    }
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIoError, path.string() + ": cannot write the survey picture: " + e.what());
  }
  return Status::Ok();
}

}  // namespace vlp::calibration
