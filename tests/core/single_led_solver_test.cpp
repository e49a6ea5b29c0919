#include "core/single_led_solver.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "tests/core/solver_test_scene.h"

namespace vlp {
namespace {

using test::observe;
using test::scene_camera;
using test::scene_led;
using test::scene_mount;

constexpr double kExactM = 1e-9;
constexpr double kExactRad = 1e-10;

void expect_pose_near(const Pose2& got, const Pose2& want, double tol_m, double tol_rad) {
  EXPECT_NEAR(got.x_m, want.x_m, tol_m);
  EXPECT_NEAR(got.y_m, want.y_m, tol_m);
  EXPECT_NEAR(got.z_m, want.z_m, tol_m);
  EXPECT_NEAR(wrap_angle_rad(got.yaw_rad - want.yaw_rad), 0.0, tol_rad);
}

// The yaw a sensor would report at the observation's exposure instant.
YawMeasurement yaw_at_observation(const Pose2& frame_pose, const LedObservation& o, double sigma_rad = 0.005) {
  return YawMeasurement{wrap_angle_rad(frame_pose.yaw_rad + o.frame_to_observation.yaw_rad), sigma_rad};
}

// Area-equivalent diameter of the disc's image, from its rim projected
// point by point: an independent check of predicted_diameter_px.
double imaged_rim_diameter_px(const CameraModel& camera, const Mount& mount, const Pose2& pose, const Led& led) {
  constexpr int kRimPoints = 3600;
  double twice_area = 0.0;
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  for (int i = 0; i <= kRimPoints; ++i) {
    const double t = 2.0 * std::numbers::pi * i / kRimPoints;
    Led rim = led;
    rim.position_m += 0.5 * led.diameter_m * Eigen::Vector3d(std::cos(t), std::sin(t), 0.0);
    const auto seen = predict_observation(camera, mount, pose, rim);
    EXPECT_TRUE(seen.has_value());
    const Eigen::Vector2d px = seen->centre_px;
    if (i > 0) twice_area += previous.x() * px.y() - px.x() * previous.y();
    previous = px;
  }
  return 2.0 * std::sqrt(std::abs(0.5 * twice_area) / std::numbers::pi);
}

TEST(DiameterModel, IsExactForAPinholeDiscParallelToTheImage) {
  CameraModel camera = scene_camera();
  camera.distortion = {};
  const Pose2 pose{0.3, -0.2, 0.0, 0.7};
  const Led led = scene_led(1, 1.0, 0.4);  // off-axis, but parallel to the sensor
  const auto predicted = predict_observation(camera, Mount{}, pose, led);
  ASSERT_TRUE(predicted.has_value());
  EXPECT_NEAR(predicted->diameter_px, std::sqrt(camera.fx_px * camera.fy_px) * 0.15 / 2.73, 1e-9);
  EXPECT_NEAR(imaged_rim_diameter_px(camera, Mount{}, pose, led) / predicted->diameter_px, 1.0, 1e-5);
}

TEST(DiameterModel, MatchesTheImagedRimWithTiltAndDistortion) {
  const CameraModel camera = scene_camera();
  const Mount mount = scene_mount();
  const Led led = scene_led(1, 0.0, 0.0);
  for (const Pose2& pose : {Pose2{0.0, 0.0, 0.0, 0.0}, Pose2{0.9, 0.5, 0.0, 0.3}, Pose2{-0.8, 0.6, 0.0, 2.0}}) {
    const auto predicted = predict_observation(camera, mount, pose, led);
    ASSERT_TRUE(predicted.has_value());
    // First order in the disc's angular size (0.15 m at ~2.6 m): the rest is
    // a few 1e-4.
    EXPECT_NEAR(imaged_rim_diameter_px(camera, mount, pose, led) / predicted->diameter_px, 1.0, 2e-3)
        << pose.x_m << " " << pose.y_m;
  }
}

TEST(SingleLedSolver, MatchesTheHandWorkedPinholeCase) {
  // Pinhole, camera at base_link, LED at (1, 2, 2.5), robot at (0.8, 1.7, 0)
  // facing +y (yaw pi/2): the LED is 0.3 m ahead (base x) and 0.2 m to the
  // right (base -y), 2.5 m up, so p_cam = (0.3, -0.2, 2.5).
  CameraModel camera = scene_camera();
  camera.distortion = {};
  camera.fy_px = camera.fx_px;
  const double f = camera.fx_px;
  LedObservation o;
  o.led = Led{7, 2000.0, Eigen::Vector3d(1.0, 2.0, 2.5), 0.15};
  o.u_px = camera.cx_px + f * 0.3 / 2.5;
  o.v_px = camera.cy_px + f * -0.2 / 2.5;
  o.diameter_px = f * 0.15 / 2.5;  // Z = f D / d, the paper's similar triangles
  const auto fix = solve_single_led(o, YawMeasurement{std::numbers::pi / 2, 0.01}, camera, Mount{});
  ASSERT_TRUE(fix.ok()) << fix.error().message;
  expect_pose_near(fix->pose, Pose2{0.8, 1.7, 0.0, std::numbers::pi / 2}, kExactM, kExactRad);
  EXPECT_EQ(fix->led_ids, std::vector<std::uint32_t>{7});
  EXPECT_FALSE(fix->yaw_estimated);
}

TEST(SingleLedSolver, IsExactWithTiltDistortionAndMotion) {
  const CameraModel camera = scene_camera();
  const Mount mount = scene_mount();
  const Led led = scene_led(1, 3.0, 2.0);
  // Robot positions all around the LED, so it is seen across the sensor.
  int solved = 0;
  for (double dx = -0.9; dx <= 0.91; dx += 0.3) {
    for (double dy = -0.6; dy <= 0.61; dy += 0.3) {
      const Pose2 truth{3.0 + dx, 2.0 + dy, 0.003, 0.4 + dx};
      // 12 ms into the frame the robot has driven 1 cm and turned 0.012 rad.
      const Pose2 motion{0.0096, 0.0004, 0.0, 0.012};
      const auto o = observe(camera, mount, truth, led, motion);
      ASSERT_TRUE(o.has_value());
      if (o->u_px < 0 || o->u_px > camera.width_px || o->v_px < 0 || o->v_px > camera.height_px) continue;
      const auto fix = solve_single_led(*o, yaw_at_observation(truth, *o), camera, mount);
      ASSERT_TRUE(fix.ok()) << fix.error().message;
      expect_pose_near(fix->pose, truth, kExactM, kExactRad);
      ++solved;
    }
  }
  EXPECT_GE(solved, 25);  // most of the 35 see the LED, from corner to corner
}

TEST(SingleLedSolver, FloorDepthIsExactAloneAndFused) {
  const CameraModel camera = scene_camera();
  const Mount mount = scene_mount();
  const Pose2 truth{1.1, -0.4, 0.0, -2.5};
  const auto o = observe(camera, mount, truth, scene_led(2, 1.6, 0.2), Pose2{-0.004, 0.001, 0.0, -0.02});
  ASSERT_TRUE(o.has_value());
  const YawMeasurement yaw = yaw_at_observation(truth, *o);

  SingleLedOptions floor_only;
  floor_only.floor = FlatFloor{0.0, 0.005};
  floor_only.use_diameter = false;
  const auto a = solve_single_led(*o, yaw, camera, mount, floor_only);
  ASSERT_TRUE(a.ok()) << a.error().message;
  expect_pose_near(a->pose, truth, kExactM, kExactRad);

  SingleLedOptions fused;
  fused.floor = FlatFloor{0.0, 0.005};
  const auto b = solve_single_led(*o, yaw, camera, mount, fused);
  ASSERT_TRUE(b.ok()) << b.error().message;
  expect_pose_near(b->pose, truth, kExactM, kExactRad);
  EXPECT_NEAR(b->chi_square, 0.0, 1e-12);
  EXPECT_EQ(b->degrees_of_freedom, 1);
}

TEST(SingleLedSolver, FusionFollowsTheSmallerVariance) {
  const CameraModel camera = scene_camera();
  const Mount mount = scene_mount();
  const Pose2 truth{0.5, 0.5, 0.0, 0.3};
  auto o = observe(camera, mount, truth, scene_led(3, 0.9, 0.7));
  ASSERT_TRUE(o.has_value());
  // A diameter 2 % too large puts the camera about 5 cm too high.
  o->diameter_px *= 1.02;
  const YawMeasurement yaw = yaw_at_observation(truth, *o);

  const auto diameter_only = solve_single_led(*o, yaw, camera, mount);
  ASSERT_TRUE(diameter_only.ok());
  EXPECT_GT(diameter_only->pose.z_m, 0.04);

  SingleLedOptions tight_floor;
  tight_floor.floor = FlatFloor{0.0, 1e-4};
  const auto tight = solve_single_led(*o, yaw, camera, mount, tight_floor);
  ASSERT_TRUE(tight.ok());
  EXPECT_NEAR(tight->pose.z_m, 0.0, 1e-3);
  EXPECT_LT(tight->covariance(2, 2), diameter_only->covariance(2, 2));
  // The 2 % disagreement is many sigmas of the two depths together.
  EXPECT_GT(tight->chi_square, 9.0);

  SingleLedOptions loose_floor;
  loose_floor.floor = FlatFloor{0.0, 10.0};
  const auto loose = solve_single_led(*o, yaw, camera, mount, loose_floor);
  ASSERT_TRUE(loose.ok());
  EXPECT_NEAR(loose->pose.z_m, diameter_only->pose.z_m, 1e-3);
}

TEST(SingleLedSolver, CovarianceMatchesMonteCarlo) {
  const CameraModel camera = scene_camera();
  const Mount mount = scene_mount();
  const Pose2 truth{2.0, 1.0, 0.0, 0.8};
  const auto exact = observe(camera, mount, truth, scene_led(4, 2.9, 1.6), Pose2{0.01, 0.0, 0.0, 0.01});
  ASSERT_TRUE(exact.has_value());
  const YawMeasurement yaw = yaw_at_observation(truth, *exact, 0.3 * std::numbers::pi / 180.0);
  SingleLedOptions options;
  options.floor = FlatFloor{0.0, 0.01};

  const auto nominal = solve_single_led(*exact, yaw, camera, mount, options);
  ASSERT_TRUE(nominal.ok());
  const Eigen::Matrix4d predicted = [&] {
    static constexpr int kIndex[4] = {0, 1, 2, 5};
    Eigen::Matrix4d m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) m(i, j) = nominal->covariance(kIndex[i], kIndex[j]);
    return m;
  }();

  std::mt19937 rng(42);
  std::normal_distribution<double> unit(0.0, 1.0);
  constexpr int kTrials = 4000;
  Eigen::Matrix4d sum = Eigen::Matrix4d::Zero();
  for (int t = 0; t < kTrials; ++t) {
    LedObservation o = *exact;
    o.u_px += o.centre_sigma_px * unit(rng);
    o.v_px += o.centre_sigma_px * unit(rng);
    o.diameter_px += o.diameter_sigma_px * unit(rng);
    const YawMeasurement noisy_yaw{yaw.yaw_rad + yaw.sigma_rad * unit(rng), yaw.sigma_rad};
    SingleLedOptions noisy_options = options;
    noisy_options.floor->z_m += options.floor->sigma_m * unit(rng);
    const auto fix = solve_single_led(o, noisy_yaw, camera, mount, noisy_options);
    ASSERT_TRUE(fix.ok());
    const Eigen::Vector4d e(fix->pose.x_m - truth.x_m, fix->pose.y_m - truth.y_m, fix->pose.z_m - truth.z_m,
                            wrap_angle_rad(fix->pose.yaw_rad - truth.yaw_rad));
    sum += e * e.transpose();
  }
  const Eigen::Matrix4d sample = sum / kTrials;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(sample(i, i) / predicted(i, i), 1.0, 0.2) << "axis " << i;
  }
  const double predicted_xy = predicted(0, 1) / std::sqrt(predicted(0, 0) * predicted(1, 1));
  const double sample_xy = sample(0, 1) / std::sqrt(sample(0, 0) * sample(1, 1));
  EXPECT_NEAR(sample_xy, predicted_xy, 0.1);
  EXPECT_EQ(nominal->covariance(3, 3), kUnobservedVariance);
  EXPECT_EQ(nominal->covariance(4, 4), kUnobservedVariance);
  EXPECT_NEAR(nominal->yaw_sigma_rad(), yaw.sigma_rad, 1e-9);
}

TEST(SingleLedSolver, RejectsBadInputWithTheValueNamed) {
  const CameraModel camera = scene_camera();
  const Mount mount = scene_mount();
  const Pose2 truth{0.0, 0.0, 0.0, 0.0};
  const auto good = observe(camera, mount, truth, scene_led(5, 0.4, 0.3));
  ASSERT_TRUE(good.has_value());
  const YawMeasurement yaw{0.0, 0.01};
  auto expect_error = [&](const LedObservation& o, const YawMeasurement& y, const SingleLedOptions& options,
                          ErrorCode code, const std::string& needle) {
    const auto fix = solve_single_led(o, y, camera, mount, options);
    ASSERT_FALSE(fix.ok()) << needle;
    EXPECT_EQ(fix.error().code, code) << fix.error().message;
    EXPECT_NE(fix.error().message.find(needle), std::string::npos) << fix.error().message;
  };
  LedObservation o = *good;
  o.u_px = NAN;
  expect_error(o, yaw, {}, ErrorCode::kInvalidArgument, "LED 5 centre (nan");
  o = *good;
  o.diameter_px = 0.0;
  expect_error(o, yaw, {}, ErrorCode::kInvalidArgument, "diameter_px 0.0");
  o = *good;
  o.centre_sigma_px = -1.0;
  expect_error(o, yaw, {}, ErrorCode::kInvalidArgument, "centre_sigma_px");
  o = *good;
  o.u_px = 9000.0;
  expect_error(o, yaw, {}, ErrorCode::kInvalidArgument, "outside the 2048x1536 sensor");
  o = *good;
  o.frame_to_observation.yaw_rad = INFINITY;
  expect_error(o, yaw, {}, ErrorCode::kInvalidArgument, "frame_to_observation");
  expect_error(*good, YawMeasurement{0.0, 0.0}, {}, ErrorCode::kInvalidArgument, "yaw sigma");
  expect_error(*good, YawMeasurement{NAN, 0.1}, {}, ErrorCode::kInvalidArgument, "yaw nan");
  SingleLedOptions no_size;
  no_size.use_diameter = false;
  expect_error(*good, yaw, no_size, ErrorCode::kInvalidArgument, "needs a flat floor");
  // The floor puts the camera above this LED.
  SingleLedOptions high_floor;
  high_floor.floor = FlatFloor{2.7, 0.01};
  expect_error(*good, yaw, high_floor, ErrorCode::kNoSolution, "not above the camera");

  CameraModel bad_camera = camera;
  bad_camera.fx_px = 0.0;
  EXPECT_FALSE(solve_single_led(*good, yaw, bad_camera, mount).ok());
  Mount bad_mount = mount;
  bad_mount.rotation(0, 0) = 2.0;
  EXPECT_FALSE(solve_single_led(*good, yaw, camera, bad_mount).ok());
}

TEST(SingleLedSolver, RejectsADiscSeenEdgeOn) {
  // A camera looking forward (optical axis along base x) sees a ceiling disc
  // at its image centre exactly edge-on.
  const CameraModel camera = scene_camera();
  Mount forward;
  forward.rotation << 0, 0, 1,  //
      -1, 0, 0,                 //
      0, -1, 0;
  LedObservation o;
  o.led = scene_led(6, 3.0, 0.0);
  o.u_px = camera.cx_px;
  o.v_px = camera.cy_px;
  o.diameter_px = 20.0;
  const auto fix = solve_single_led(o, YawMeasurement{0.0, 0.01}, camera, forward);
  ASSERT_FALSE(fix.ok());
  EXPECT_EQ(fix.error().code, ErrorCode::kNoSolution);
  EXPECT_NE(fix.error().message.find("edge-on"), std::string::npos) << fix.error().message;
}

}  // namespace
}  // namespace vlp
