// Issue 12's edge-strip regressions, rebuilt with the simulator: an
// unmodulated strip light cut by the image's edge beside an LED fully in
// view, once on a moving robot (1280x1024, wide lens, a mount turned by 90
// degrees; the strip across the top-left corner) and once under harsh
// imaging (2048x1536, 3x read noise, PSF 1.8 px, 4x exposure, gamma 2.2,
// 2 % ambient; the strip cut by the bottom edge, near the left one). The
// fit through such a strip's edges once ran off to v = -4.79e6 px, the
// detection was emitted and replay wrote nothing. Now: no detection outside
// the image, the strip gets no id, the LED is identified and every frame
// fixed within 2 cm.

#include <filesystem>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/camera_model.h"
#include "evaluation/recording_score.h"
#include "recording/recording_reader.h"
#include "sim/camera_pose.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/scenario_common.h"
#include "sim/simulation.h"
#include "tools/replay/replay.h"

namespace vlp {
namespace {

constexpr int kFrames = 6;
constexpr double kFirstFrameS = 0.2;
constexpr double kCeilingM = 2.8;

// The ceiling point (at height z_m in the map) that pixel (u, v) sees from
// `pose`.
Eigen::Vector3d ceiling_at_pixel(const CameraModel& camera, const Mount& mount, const Pose2& pose, double u_px,
                                 double v_px, double z_m) {
  const sim::CameraPose cam = sim::camera_pose_in_map(pose, mount);
  const Eigen::Vector2d n = undistort_pixel(camera, Eigen::Vector2d(u_px, v_px));
  const Eigen::Vector3d ray = cam.rotation * Eigen::Vector3d(n.x(), n.y(), 1.0);
  const double s = (z_m - cam.translation_m.z()) / ray.z();
  return cam.translation_m + s * ray;
}

// A strip light through the ceiling points seen at pixels a and b, running
// on past both by `overhang_m` (past the image edge where a pixel lies on it).
sim::LightSource strip_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double width_m,
                               double overhang_a_m, double overhang_b_m) {
  const Eigen::Vector2d along = (b - a).head<2>().normalized();
  const Eigen::Vector3d from = a - overhang_a_m * Eigen::Vector3d(along.x(), along.y(), 0.0);
  const Eigen::Vector3d to = b + overhang_b_m * Eigen::Vector3d(along.x(), along.y(), 0.0);
  const Eigen::Vector3d centre = 0.5 * (from + to);
  return sim::make_strip_light(centre.x(), centre.y(), centre.z(), (to - from).head<2>().norm(), width_m,
                               std::atan2(along.y(), along.x()), 255.0);
}

// Frames from kFirstFrameS at 30 Hz along `builder`'s motion, which then
// holds still; the pose the first frame sees its middle rows from.
Pose2 set_motion(sim::ScenarioSpec& spec, sim::TrajectoryBuilder& builder) {
  builder.hold(1.0);
  auto trajectory = builder.build();
  EXPECT_TRUE(trajectory.ok()) << trajectory.error().message;
  if (trajectory) spec.trajectory = std::move(*trajectory);
  for (int k = 0; k < kFrames; ++k) spec.frame_times_s.push_back(kFirstFrameS + k / sim::kFrameRateHz);
  return spec.trajectory.pose_at(kFirstFrameS + spec.camera.row_mid_exposure_s(spec.camera.height_px / 2));
}

// edge-strip-moving: the robot drives at 0.5 m/s; the strip crosses the
// image's top-left corner, the LED lies near the middle.
Expected<sim::ScenarioSpec> moving_scene() {
  sim::ScenarioSpec spec;
  spec.name = "edge-strip-moving";
  spec.camera.width_px = 1280;
  spec.camera.height_px = 1024;
  spec.camera.fx_px = 1108.3;
  spec.camera.fy_px = 1107.6;
  spec.camera.cx_px = 641.9;
  spec.camera.cy_px = 509.1;
  spec.camera.distortion = {-0.118, 0.092, -0.00031, 0.00047, -0.021};
  spec.camera.line_time_s = 20e-6;
  spec.camera.exposure_s = 40e-6;
  spec.mount.translation_m = Eigen::Vector3d(0.12, -0.03, 0.31);
  spec.mount.rotation = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sim::TrajectoryBuilder builder(Pose2{4.9, 4.45, 0.0, -0.035});
  builder.change_speed(0.5, 0.1).straight(0.3).change_speed(0.0, 0.5);
  const Pose2 seen_from = set_motion(spec, builder);
  const Eigen::Vector3d led = ceiling_at_pixel(spec.camera, spec.mount, seen_from, 600.0, 630.0, kCeilingM);
  spec.map.building = "edge-strip";
  spec.map.leds = {sim::make_led(25, 4545.4545, led.x(), led.y(), led.z(), 0.10)};
  // Corner to corner of the top-left: from the left edge 50 px down to the
  // top edge 220 px in, 6 cm wide, running on past both edges.
  spec.interference = {strip_through(ceiling_at_pixel(spec.camera, spec.mount, seen_from, 0.0, 50.0, kCeilingM),
                                     ceiling_at_pixel(spec.camera, spec.mount, seen_from, 220.0, 0.0, kCeilingM),
                                     0.06, 0.5, 0.5)};
  if (Status s = sim::validate(spec); !s) return s.error();
  return spec;
}

// edge-strip-harsh: the robot stands; the strip runs from inside the image
// out across its bottom edge close to the left one; harsh imaging.
Expected<sim::ScenarioSpec> harsh_scene() {
  sim::ScenarioSpec spec;
  spec.name = "edge-strip-harsh";
  spec.camera.width_px = 2048;
  spec.camera.height_px = 1536;
  spec.camera.fx_px = spec.camera.fy_px = 2196.0;
  spec.camera.cx_px = 1021.7;
  spec.camera.cy_px = 770.4;
  spec.camera.distortion = {-0.0815, 0.0612, 0.00042, -0.00061, 0.0};
  spec.camera.line_time_s = 20e-6;
  spec.camera.exposure_s = 4 * 50e-6;
  spec.mount = sim::scenario_mount();
  spec.optics.read_noise_dn *= 3.0;
  spec.optics.blur_sigma_px = 1.8;
  spec.optics.gamma = 2.2;
  spec.optics.ambient_fraction = 0.02;
  sim::TrajectoryBuilder builder(Pose2{3.56, 0.964, 0.0, 1.179});
  const Pose2 pose = set_motion(spec, builder);
  const Eigen::Vector3d led = ceiling_at_pixel(spec.camera, spec.mount, pose, 1255.0, 1020.0, 2.73);
  spec.map.building = "edge-strip";
  spec.map.leds = {sim::make_led(2, 2631.5789, led.x(), led.y(), led.z(), 0.15)};
  spec.interference = {strip_through(ceiling_at_pixel(spec.camera, spec.mount, pose, 245.0, 1095.0, 2.73),
                                     ceiling_at_pixel(spec.camera, spec.mount, pose, 60.0, 1530.0, 2.73), 0.05,
                                     0.0, 0.5)};
  if (Status s = sim::validate(spec); !s) return s.error();
  return spec;
}

struct Replayed {
  Recording recording;
  replay::ReplayResult result;
  evaluation::RecordingScore score;
};

Replayed simulate_and_replay(const sim::ScenarioSpec& spec) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vlp-" + spec.name + "-" + std::to_string(std::random_device{}()));
  auto simulation = sim::Simulation::create(spec, sim::SimulationOptions{});
  EXPECT_TRUE(simulation.ok()) << simulation.error().message;
  sim::OutputOptions out;
  out.threads = 2;
  auto written = sim::write_recording(*simulation, dir, out);
  EXPECT_TRUE(written.ok()) << written.error().message;
  auto recording = read_recording(dir);
  EXPECT_TRUE(recording.ok()) << recording.error().message;
  auto result = replay::replay_recording(*recording, replay::ReplayOptions{});
  EXPECT_TRUE(result.ok()) << result.error().message;
  Replayed r{*recording, *result, evaluation::score_recording(*recording, result->positions, result->detections)};
  std::filesystem::remove_all(dir);
  return r;
}

void expect_fixed_and_inside(const Replayed& r) {
  const CameraModel& camera = r.recording.meta.camera;
  bool strip_seen = false;
  for (const DetectionRow& d : r.result.detections) {
    EXPECT_TRUE(d.u_px >= 0.0 && d.u_px <= camera.width_px - 1.0 && d.v_px >= 0.0 &&
                d.v_px <= camera.height_px - 1.0)
        << "detection at (" << d.u_px << ", " << d.v_px << ")";
    EXPECT_GT(d.diameter_px, 0.0);
    EXPECT_LE(d.diameter_px, camera.width_px);
    if (!d.led_id) strip_seen = true;
  }
  // The strip was there to be refused (else this test tests nothing).
  EXPECT_TRUE(strip_seen);
  ASSERT_TRUE(r.score.detections && r.score.positions);
  const evaluation::DetectionScore& d = *r.score.detections;
  EXPECT_EQ(d.outside_image, 0u);
  EXPECT_EQ(d.wrong_ids, 0u);
  EXPECT_EQ(d.ids_on_non_leds, 0u);
  EXPECT_EQ(d.fully_in_view, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(d.fully_in_view_identified, d.fully_in_view);
  const evaluation::SourceScore* vlp = r.score.positions->find("vlp");
  ASSERT_NE(vlp, nullptr);
  EXPECT_EQ(vlp->count, static_cast<std::size_t>(kFrames));
  EXPECT_LT(vlp->horizontal_error_cm.max, 2.0);
}

TEST(EdgeStripTest, MovingStripAcrossTheTopLeftCornerIsNoLedAndTheLedIsFixed) {
  auto spec = moving_scene();
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  expect_fixed_and_inside(simulate_and_replay(*spec));
}

TEST(EdgeStripTest, HarshStripAcrossTheBottomEdgeIsNoLedAndTheLedIsFixed) {
  auto spec = harsh_scene();
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  expect_fixed_and_inside(simulate_and_replay(*spec));
}

}  // namespace
}  // namespace vlp
