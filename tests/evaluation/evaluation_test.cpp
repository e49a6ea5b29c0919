#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/solver_common.h"
#include "evaluation/detection_score.h"
#include "evaluation/error_stats.h"
#include "evaluation/position_score.h"
#include "evaluation/score_table.h"
#include "evaluation/truth_track.h"

namespace vlp::evaluation {
namespace {

constexpr TimeNs kMs = 1'000'000;

TEST(ErrorStatsTest, MatchesHandComputedPercentiles) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, NAN};
  const ErrorStats s = summarize(v);
  EXPECT_EQ(s.count, 10u);
  EXPECT_DOUBLE_EQ(s.mean, 5.5);
  EXPECT_DOUBLE_EQ(s.median, 5.5);
  EXPECT_DOUBLE_EQ(s.p90, 9.1);  // rank 0.9 * 9 = 8.1 between 9 and 10
  EXPECT_DOUBLE_EQ(s.max, 10.0);
  EXPECT_EQ(summarize(std::vector<double>{}).count, 0u);
}

TEST(TruthTrackTest, InterpolatesAcrossPi) {
  const std::vector<PoseRow> rows = {{0, 0.0, 0.0, 0.0, std::numbers::pi - 0.1},
                                     {10 * kMs, 1.0, 2.0, 0.0, -std::numbers::pi + 0.1}};
  const TruthTrack truth(rows);
  const auto mid = truth.at(5 * kMs);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->x_m, 0.5, 1e-12);
  EXPECT_NEAR(mid->y_m, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(mid->yaw_rad), std::numbers::pi, 1e-9);
  EXPECT_FALSE(truth.at(11 * kMs));
  EXPECT_TRUE(truth.at(11 * kMs, 2 * kMs));
}

TEST(PositionScoreTest, ErrorsAndCoveragePerSource) {
  const std::vector<PoseRow> truth_rows = {{0, 0.0, 0.0, 0.0, 0.0}, {1000 * kMs, 1.0, 0.0, 0.0, 0.0}};
  const TruthTrack truth(truth_rows);
  std::vector<PositionRow> positions;
  positions.push_back({100 * kMs, 0.10 + 0.01, 0.0, 0.0, 0.0, PositionSource::kVlp, {1}});       // 1 cm
  positions.push_back({200 * kMs, 0.20, 0.03, 0.0, 0.0, PositionSource::kVlp, {1}});             // 3 cm
  positions.push_back({300 * kMs, 0.30, 0.0, 0.0, std::numbers::pi / 180, PositionSource::kOdom, {}});  // 0 cm, 1 deg
  const std::vector<TimeNs> frames = {100 * kMs, 200 * kMs, 300 * kMs, 400 * kMs, 400 * kMs};
  const PositionScore s = score_positions(positions, truth, frames);
  EXPECT_EQ(s.frames, 4u);
  const SourceScore* vlp = s.find("vlp");
  const SourceScore* odom = s.find("odom");
  const SourceScore* all = s.find("all");
  ASSERT_TRUE(vlp && odom && all);
  EXPECT_EQ(vlp->count, 2u);
  EXPECT_NEAR(vlp->horizontal_error_cm.mean, 2.0, 1e-9);
  EXPECT_NEAR(vlp->coverage, 0.5, 1e-12);
  EXPECT_NEAR(odom->yaw_error_deg.max, 1.0, 1e-9);
  EXPECT_NEAR(all->coverage, 0.75, 1e-12);
  EXPECT_NEAR(all->horizontal_error_cm.max, 3.0, 1e-9);
  EXPECT_NE(format_position_table(s).find("vlp"), std::string::npos);
}

TEST(DetectionScoreTest, FindsWrongIdsIdsOnLampsAndFrequencyErrors) {
  CameraModel camera;
  camera.width_px = 2048;
  camera.height_px = 1536;
  camera.fx_px = camera.fy_px = 2196.0;
  camera.cx_px = 1023.5;
  camera.cy_px = 767.5;
  camera.line_time_s = 2e-5;
  camera.exposure_s = 5e-5;
  const Mount mount;
  LedMap map;
  map.leds = {Led{1, 2000.0, Eigen::Vector3d(0.3, 0.2, 2.5), 0.15}, Led{2, 3000.0, Eigen::Vector3d(-0.3, 0.1, 2.5), 0.15}};
  const std::vector<PoseRow> truth_rows = {{0, 0.0, 0.0, 0.0, 0.0}, {1000 * kMs, 0.0, 0.0, 0.0, 0.0}};
  const TruthTrack truth(truth_rows);
  const auto p1 = predict_observation(camera, mount, Pose2{}, map.leds[0]);
  const auto p2 = predict_observation(camera, mount, Pose2{}, map.leds[1]);
  ASSERT_TRUE(p1 && p2);
  std::vector<DetectionRow> rows;
  rows.push_back({100 * kMs, "a.png", 1, 2003.0, p1->centre_px.x(), p1->centre_px.y(), p1->diameter_px});
  rows.push_back({100 * kMs, "a.png", 1, 2998.0, p2->centre_px.x(), p2->centre_px.y(), p2->diameter_px});  // wrong id
  rows.push_back({100 * kMs, "a.png", 2, 0.0, 10.0, 10.0, 20.0});  // id on a lamp in a corner
  const std::vector<TimeNs> frames = {100 * kMs, 200 * kMs};
  const DetectionScore s = score_detections(rows, map, camera, mount, truth, frames);
  EXPECT_EQ(s.correct_ids, 1u);
  EXPECT_EQ(s.wrong_ids, 1u);
  EXPECT_EQ(s.ids_on_non_leds, 1u);
  EXPECT_EQ(s.fully_in_view, 4u);  // two LEDs in two frames
  EXPECT_EQ(s.fully_in_view_identified, 1u);
  ASSERT_EQ(s.per_led.size(), 2u);
  EXPECT_NEAR(s.per_led[0].abs_error_hz.median, 3.0, 1e-9);
  EXPECT_NEAR(s.per_led[1].abs_error_hz.median, 2.0, 1e-9);
  EXPECT_EQ(s.per_led[0].fully_in_view, 2u);
  EXPECT_EQ(s.per_led[0].fully_in_view_identified, 1u);
  EXPECT_EQ(s.per_led[1].fully_in_view_identified, 0u);
  EXPECT_EQ(s.frames_with_led_fully_in_view, (std::vector<TimeNs>{100 * kMs, 200 * kMs}));
  EXPECT_EQ(s.outside_image, 0u);
  // The one correct detection has the truth diameter: no depth error.
  EXPECT_EQ(s.abs_depth_error_cm.count, 1u);
  EXPECT_NEAR(s.abs_depth_error_cm.mean, 0.0, 1e-9);
  EXPECT_NE(format_detection_table(s).find("1 wrong"), std::string::npos);
}

// Depth from the diameter: a diameter 1 % too large says the LED is 1 %
// nearer, i.e. the truth distance times (1 / 1.01 - 1). Detections off the
// sensor or with no size are counted as garbage.
TEST(DetectionScoreTest, DepthErrorFromTheDiameterAndDetectionsOutsideTheImage) {
  CameraModel camera;
  camera.width_px = 2048;
  camera.height_px = 1536;
  camera.fx_px = camera.fy_px = 2196.0;
  camera.cx_px = 1023.5;
  camera.cy_px = 767.5;
  camera.line_time_s = 2e-5;
  camera.exposure_s = 5e-5;
  const Mount mount;
  LedMap map;
  map.leds = {Led{1, 2000.0, Eigen::Vector3d(0.3, 0.2, 2.5), 0.15}};
  const std::vector<PoseRow> truth_rows = {{0, 0.0, 0.0, 0.0, 0.0}, {1000 * kMs, 0.0, 0.0, 0.0, 0.0}};
  const TruthTrack truth(truth_rows);
  const auto p = predict_observation(camera, mount, Pose2{}, map.leds[0]);
  ASSERT_TRUE(p);
  const double distance_m = map.leds[0].position_m.norm();
  std::vector<DetectionRow> rows;
  rows.push_back({100 * kMs, "a.png", 1, 2000.0, p->centre_px.x(), p->centre_px.y(), 1.01 * p->diameter_px});
  rows.push_back({200 * kMs, "b.png", 1, 2000.0, p->centre_px.x(), p->centre_px.y(), 0.98 * p->diameter_px});
  rows.push_back({200 * kMs, "b.png", std::nullopt, 0.0, -4.79e6, 20.0, 30.0});
  rows.push_back({200 * kMs, "b.png", std::nullopt, 0.0, 100.0, 1536.0, 30.0});
  rows.push_back({200 * kMs, "b.png", std::nullopt, 0.0, 100.0, 100.0, 0.0});
  const std::vector<TimeNs> frames = {100 * kMs, 200 * kMs};
  const DetectionScore s = score_detections(rows, map, camera, mount, truth, frames);
  EXPECT_EQ(s.outside_image, 3u);
  EXPECT_EQ(s.correct_ids, 2u);
  const double nearer_cm = 100.0 * distance_m * (1.0 / 1.01 - 1.0);
  const double farther_cm = 100.0 * distance_m * (1.0 / 0.98 - 1.0);
  EXPECT_NEAR(s.abs_depth_error_cm.mean, 0.5 * (std::abs(nearer_cm) + farther_cm), 1e-6);
  EXPECT_NEAR(s.depth_bias_cm, 0.5 * (nearer_cm + farther_cm), 1e-6);
  EXPECT_NE(format_detection_table(s).find("outside the image"), std::string::npos);
}

}  // namespace
}  // namespace vlp::evaluation
