#include "core/multi_led_solver.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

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

// Three LEDs like the paper's grid, and a robot between them driving at
// 0.8 m/s while turning at 1 rad/s: each LED's row is exposed at its own
// instant, so each observation has its own frame_to_observation.
struct Scene {
  CameraModel camera = scene_camera();
  Mount mount = scene_mount();
  std::vector<Led> leds{scene_led(1, 1.0, 1.0), scene_led(2, 1.9, 1.1), scene_led(3, 1.4, 1.7)};
  Pose2 truth{1.45, 1.25, 0.002, 2.2};

  std::vector<LedObservation> observations() const {
    std::vector<LedObservation> out;
    for (const Led& led : leds) {
      // Exposure instant from the row the LED would be on if still; the
      // motion model only needs to be consistent, not self-referential.
      const auto still = observe(camera, mount, truth, led);
      EXPECT_TRUE(still.has_value());
      const double dt_s = camera.row_mid_exposure_s(still->v_px);
      const Pose2 motion{0.8 * dt_s, 0.0, 0.0, 1.0 * dt_s};
      const auto o = observe(camera, mount, truth, led, motion);
      EXPECT_TRUE(o.has_value());
      out.push_back(*o);
    }
    return out;
  }
};

TEST(MultiLedSolver, IsExactWithoutAYawSensor) {
  const Scene scene;
  const auto obs = scene.observations();
  const auto fix = solve_multi_led(obs, std::nullopt, scene.camera, scene.mount);
  ASSERT_TRUE(fix.ok()) << fix.error().message;
  expect_pose_near(fix->pose, scene.truth, kExactM, kExactRad);
  EXPECT_TRUE(fix->yaw_estimated);
  EXPECT_LT(fix->residual_rms_px, 1e-8);
  EXPECT_EQ(fix->degrees_of_freedom, 9 - 4);
  EXPECT_LT(fix->chi_square, 1e-12);
  EXPECT_EQ(fix->led_ids, (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_GT(fix->iterations, 0);
}

TEST(MultiLedSolver, IsExactForAllYawsAndTwoLeds) {
  Scene scene;
  scene.leds.pop_back();
  for (double yaw = -3.1; yaw < 3.2; yaw += 0.5) {
    scene.truth.yaw_rad = yaw;
    const auto obs = scene.observations();
    const auto fix = solve_multi_led(obs, std::nullopt, scene.camera, scene.mount);
    ASSERT_TRUE(fix.ok()) << fix.error().message;
    expect_pose_near(fix->pose, scene.truth, kExactM, kExactRad);
    EXPECT_EQ(fix->degrees_of_freedom, 6 - 4);
  }
}

TEST(MultiLedSolver, IsExactWithPriorFloorAndWithoutDiameters) {
  Scene scene;
  scene.truth.z_m = 0.0;
  const auto obs = scene.observations();
  MultiLedOptions options;
  options.floor = FlatFloor{0.0, 0.005};
  options.use_diameters = false;
  const auto fix = solve_multi_led(obs, YawMeasurement{scene.truth.yaw_rad, 0.01}, scene.camera, scene.mount,
                                   options);
  ASSERT_TRUE(fix.ok()) << fix.error().message;
  expect_pose_near(fix->pose, scene.truth, kExactM, kExactRad);
  EXPECT_EQ(fix->degrees_of_freedom, 6 + 2 - 4);
}

TEST(MultiLedSolver, ConvergesFromAPoorStartToTheExactPose) {
  // The closed-form start takes each depth from the disc's size; with every
  // diameter 15 % too large it starts about 40 cm high and off sideways. The
  // centres alone (diameters unused) still fix the pose exactly.
  const Scene scene;
  auto obs = scene.observations();
  for (LedObservation& o : obs) o.diameter_px *= 1.15;
  MultiLedOptions options;
  options.use_diameters = false;
  const auto fix = solve_multi_led(obs, std::nullopt, scene.camera, scene.mount, options);
  ASSERT_TRUE(fix.ok()) << fix.error().message;
  expect_pose_near(fix->pose, scene.truth, kExactM, kExactRad);
  EXPECT_GT(fix->iterations, 3);
  EXPECT_EQ(fix->degrees_of_freedom, 6 - 4);
}

TEST(MultiLedSolver, YawPriorWrapsAndWeighsBySigma) {
  Scene scene;
  scene.truth.yaw_rad = 3.13;
  const auto obs = scene.observations();
  // A prior just across the +-pi seam from the truth is 0.02 rad away, not 6.26.
  const auto seam = solve_multi_led(obs, YawMeasurement{-3.1332, 0.01}, scene.camera, scene.mount);
  ASSERT_TRUE(seam.ok()) << seam.error().message;
  EXPECT_NEAR(wrap_angle_rad(seam->pose.yaw_rad - 3.13), 0.0, 1e-3);

  // A yaw sensor 3 degrees off: a loose prior leaves the LEDs' yaw in charge,
  // which is how a caller detects and corrects the sensor's bias...
  const double biased = scene.truth.yaw_rad + 3.0 * std::numbers::pi / 180.0;
  const auto loose = solve_multi_led(obs, YawMeasurement{biased, 0.1}, scene.camera, scene.mount);
  ASSERT_TRUE(loose.ok());
  EXPECT_NEAR(wrap_angle_rad(loose->pose.yaw_rad - scene.truth.yaw_rad), 0.0, 1e-4);
  EXPECT_GT(std::abs(wrap_angle_rad(biased - loose->pose.yaw_rad)), 10.0 * loose->yaw_sigma_rad());
  // ...while an overconfident prior drags the yaw and shows up in chi-square.
  const auto tight = solve_multi_led(obs, YawMeasurement{biased, 1e-5}, scene.camera, scene.mount);
  ASSERT_TRUE(tight.ok());
  EXPECT_NEAR(wrap_angle_rad(tight->pose.yaw_rad - biased), 0.0, 1e-3);
  EXPECT_LT(chi_square_tail_probability(tight->chi_square, tight->degrees_of_freedom), 1e-6);
}

TEST(MultiLedSolver, CovarianceAndChiSquareMatchMonteCarlo) {
  const Scene scene;
  const auto exact = scene.observations();
  const auto nominal = solve_multi_led(exact, std::nullopt, scene.camera, scene.mount);
  ASSERT_TRUE(nominal.ok());
  static constexpr int kIndex[4] = {0, 1, 2, 5};

  std::mt19937 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  constexpr int kTrials = 3000;
  Eigen::Matrix4d sum = Eigen::Matrix4d::Zero();
  double chi_square_sum = 0.0;
  for (int t = 0; t < kTrials; ++t) {
    std::vector<LedObservation> obs = exact;
    for (LedObservation& o : obs) {
      o.u_px += o.centre_sigma_px * unit(rng);
      o.v_px += o.centre_sigma_px * unit(rng);
      o.diameter_px += o.diameter_sigma_px * unit(rng);
    }
    const auto fix = solve_multi_led(obs, std::nullopt, scene.camera, scene.mount);
    ASSERT_TRUE(fix.ok());
    const Eigen::Vector4d e(fix->pose.x_m - scene.truth.x_m, fix->pose.y_m - scene.truth.y_m,
                            fix->pose.z_m - scene.truth.z_m, wrap_angle_rad(fix->pose.yaw_rad - scene.truth.yaw_rad));
    sum += e * e.transpose();
    chi_square_sum += fix->chi_square;
  }
  const Eigen::Matrix4d sample = sum / kTrials;
  for (int i = 0; i < 4; ++i) {
    const double predicted = nominal->covariance(kIndex[i], kIndex[i]);
    EXPECT_NEAR(sample(i, i) / predicted, 1.0, 0.2) << "axis " << i;
  }
  // Gaussian noise of the stated sigmas: chi-square averages its dof.
  EXPECT_NEAR(chi_square_sum / kTrials, nominal->degrees_of_freedom, 0.15 * nominal->degrees_of_freedom);
}

TEST(MultiLedSolver, AWrongAssociationFailsTheConsistencyCheck) {
  const Scene scene;
  auto obs = scene.observations();
  std::swap(obs[0].led, obs[2].led);  // the identifier mixed up LEDs 1 and 3
  const auto fix = solve_multi_led(obs, std::nullopt, scene.camera, scene.mount);
  if (!fix.ok()) {
    EXPECT_EQ(fix.error().code, ErrorCode::kNoSolution);
    return;
  }
  EXPECT_GT(fix->residual_rms_px, 5.0);
  EXPECT_LT(chi_square_tail_probability(fix->chi_square, fix->degrees_of_freedom), 1e-6);
}

TEST(MultiLedSolver, RejectsDegenerateAndBadInput) {
  const Scene scene;
  const auto obs = scene.observations();
  auto expect_error = [&](std::span<const LedObservation> o, const std::optional<YawMeasurement>& prior,
                          ErrorCode code, const std::string& needle) {
    const auto fix = solve_multi_led(o, prior, scene.camera, scene.mount);
    ASSERT_FALSE(fix.ok()) << needle;
    EXPECT_EQ(fix.error().code, code) << fix.error().message;
    EXPECT_NE(fix.error().message.find(needle), std::string::npos) << fix.error().message;
  };
  expect_error(std::span(obs).first(1), std::nullopt, ErrorCode::kInvalidArgument, "at least 2 LEDs, got 1");
  std::vector<LedObservation> many(kMaxObservationsPerFrame + 1, obs[0]);
  expect_error(many, std::nullopt, ErrorCode::kLimitExceeded, "more than 64");
  std::vector<LedObservation> twice{obs[0], obs[1], obs[0]};
  expect_error(twice, std::nullopt, ErrorCode::kInvalidArgument, "LED 1 is observed twice");
  auto bad = obs;
  bad[1].diameter_px = -3.0;
  expect_error(bad, std::nullopt, ErrorCode::kInvalidArgument, "LED 2 diameter_px -3");
  bad = obs;
  bad[2].v_px = INFINITY;
  expect_error(bad, std::nullopt, ErrorCode::kInvalidArgument, "LED 3 centre");
  expect_error(obs, YawMeasurement{0.0, -1.0}, ErrorCode::kInvalidArgument, "yaw sigma");

  // Two LEDs hanging one above the other: no yaw without a prior.
  Scene stacked;
  stacked.leds = {scene_led(1, 1.5, 1.3, 2.73), scene_led(2, 1.5, 1.3, 2.2)};
  const auto stacked_obs = stacked.observations();
  expect_error(stacked_obs, std::nullopt, ErrorCode::kNoSolution, "yaw undetermined");
  const auto with_prior =
      solve_multi_led(stacked_obs, YawMeasurement{stacked.truth.yaw_rad, 0.01}, stacked.camera, stacked.mount);
  ASSERT_TRUE(with_prior.ok()) << with_prior.error().message;
  expect_pose_near(with_prior->pose, stacked.truth, 1e-8, 1e-9);
}

TEST(ChiSquare, TailProbabilityMatchesTables) {
  EXPECT_NEAR(chi_square_tail_probability(9.488, 4), 0.05, 0.005);
  EXPECT_NEAR(chi_square_tail_probability(18.307, 10), 0.05, 0.003);
  EXPECT_NEAR(chi_square_tail_probability(23.209, 10), 0.01, 0.002);
  EXPECT_EQ(chi_square_tail_probability(5.0, 0), 1.0);
  EXPECT_EQ(chi_square_tail_probability(0.0, 3), 1.0);
}

}  // namespace
}  // namespace vlp
