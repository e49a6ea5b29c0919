#include "core/camera_model.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace vlp {
namespace {

CameraModel distorted_camera() {
  CameraModel c;
  c.width_px = 1000;
  c.height_px = 800;
  c.fx_px = 1000.0;
  c.fy_px = 1100.0;
  c.cx_px = 500.0;
  c.cy_px = 400.0;
  c.distortion = {0.1, 0.01, 0.001, 0.002, 0.001};
  c.line_time_s = 2e-5;
  c.exposure_s = 5e-5;
  return c;
}

TEST(CameraModel, ProjectMatchesHandComputedOpenCvModel) {
  // x = 0.2, y = -0.1: r2 = 0.05, radial = 1 + 0.1*0.05 + 0.01*0.0025 + 0.001*0.000125
  // = 1.005025125; xd = 0.2*radial + 2*p1*x*y + p2*(r2 + 2x^2) = 0.201225025;
  // yd = -0.1*radial + p1*(r2 + 2y^2) + 2*p2*x*y = -0.1005125125.
  const auto px = project(distorted_camera(), Eigen::Vector3d(0.4, -0.2, 2.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 1000.0 * 0.201225025 + 500.0, 1e-9);
  EXPECT_NEAR(px->y(), 1100.0 * -0.1005125125 + 400.0, 1e-9);
}

TEST(CameraModel, ZeroDistortionIsPinhole) {
  CameraModel c = distorted_camera();
  c.distortion = {};
  const auto px = project(c, Eigen::Vector3d(0.3, 0.6, 3.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 500.0 + 1000.0 * 0.1, 1e-12);
  EXPECT_NEAR(px->y(), 400.0 + 1100.0 * 0.2, 1e-12);
  const Eigen::Vector2d n = undistort_pixel(c, *px);
  EXPECT_NEAR(n.x(), 0.1, 1e-12);
  EXPECT_NEAR(n.y(), 0.2, 1e-12);
}

TEST(CameraModel, UndistortInvertsDistortionAcrossTheSensor) {
  const CameraModel c = distorted_camera();
  double worst_px = 0.0;
  for (double v = 0.0; v <= c.height_px; v += 40.0) {
    for (double u = 0.0; u <= c.width_px; u += 50.0) {
      const Eigen::Vector2d pixel(u, v);
      const Eigen::Vector2d back = distort_to_pixel(c, undistort_pixel(c, pixel));
      worst_px = std::max(worst_px, (back - pixel).norm());
    }
  }
  EXPECT_LT(worst_px, 1e-4);
}

TEST(CameraModel, ProjectThenUndistortRecoversTheRay) {
  const CameraModel c = distorted_camera();
  for (double x = -0.45; x <= 0.45; x += 0.15) {
    for (double y = -0.35; y <= 0.35; y += 0.1) {
      const Eigen::Vector3d p(x * 2.5, y * 2.5, 2.5);
      const auto px = project(c, p);
      ASSERT_TRUE(px.has_value()) << x << " " << y;
      const Eigen::Vector2d n = undistort_pixel(c, *px);
      EXPECT_NEAR(n.x(), x, 1e-10);
      EXPECT_NEAR(n.y(), y, 1e-10);
    }
  }
}

TEST(CameraModel, StrongBarrelDistortionStillInverts) {
  CameraModel c = distorted_camera();
  c.distortion = {-0.3, 0.1, -0.0005, 0.0008, -0.01};
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1000, 800), Eigen::Vector2d(10, 790),
                                      Eigen::Vector2d(523.4, 391.2)}) {
    const Eigen::Vector2d back = distort_to_pixel(c, undistort_pixel(c, pixel));
    EXPECT_LT((back - pixel).norm(), 1e-4) << pixel.transpose();
  }
}

TEST(CameraModel, DistortionJacobianMatchesFiniteDifferences) {
  const CameraModel c = distorted_camera();
  const Eigen::Vector2d p(0.31, -0.22);
  const Eigen::Matrix2d j = distortion_jacobian(c, p);
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d dp = Eigen::Vector2d::Zero();
    dp[k] = h;
    // distort_to_pixel scales by fx, fy; undo it to compare with the
    // normalized-coordinate Jacobian.
    const Eigen::Vector2d diff = (distort_to_pixel(c, p + dp) - distort_to_pixel(c, p - dp)) / (2.0 * h);
    EXPECT_NEAR(j(0, k), diff.x() / c.fx_px, 1e-8);
    EXPECT_NEAR(j(1, k), diff.y() / c.fy_px, 1e-8);
  }
}

TEST(CameraModel, ProjectRejectsPointsBehindOrBeyondTheFold) {
  const CameraModel c = distorted_camera();
  EXPECT_FALSE(project(c, Eigen::Vector3d(0.1, 0.1, -1.0)).has_value());
  EXPECT_FALSE(project(c, Eigen::Vector3d(0.1, 0.1, 0.0)).has_value());
  EXPECT_FALSE(project(c, Eigen::Vector3d(NAN, 0.1, 1.0)).has_value());
  CameraModel barrel = c;
  barrel.distortion = {-0.4, 0.0, 0.0, 0.0, 0.0};
  // x*(1 - 0.4 x^2) turns back at x = 1/sqrt(1.2) ~ 0.913: beyond it a point
  // would be imaged nearer the centre than points inside it.
  EXPECT_TRUE(project(barrel, Eigen::Vector3d(0.8, 0.0, 1.0)).has_value());
  EXPECT_FALSE(project(barrel, Eigen::Vector3d(1.0, 0.0, 1.0)).has_value());
  // Past the second fold (x > sqrt(2.5) ~ 1.58, where 1 - 0.4 x^2 < 0 too)
  // both stretches are negative and the Jacobian's determinant is positive
  // again: the polynomial sends x = 3 to -7.8, i.e. through the centre.
  EXPECT_FALSE(project(barrel, Eigen::Vector3d(3.0, 0.0, 1.0)).has_value());
  // Issue 12's held-out lens, an LED 67 degrees off the axis (6 m ahead
  // under a 2.5 m ceiling): it was imaged near the middle, 13 px across.
  CameraModel wide = c;
  wide.distortion = {-0.118, 0.092, -0.00031, 0.00047, -0.021};
  EXPECT_TRUE(project(wide, Eigen::Vector3d(0.5, 0.3, 1.0)).has_value());
  EXPECT_FALSE(project(wide, Eigen::Vector3d(2.3, 0.1, 1.0)).has_value());
}

TEST(CameraModel, RowMidExposure) {
  const CameraModel c = distorted_camera();
  EXPECT_DOUBLE_EQ(c.row_mid_exposure_s(100.0), 100.0 * 2e-5 + 2.5e-5);
}

TEST(CameraModelValidate, AcceptsAGoodCamera) { EXPECT_TRUE(validate(distorted_camera()).ok()); }

TEST(CameraModelValidate, RejectsEachBadField) {
  auto expect_bad = [](CameraModel c, const std::string& needle) {
    const Status s = validate(c);
    ASSERT_FALSE(s.ok()) << needle;
    EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(s.error().message.find(needle), std::string::npos) << s.error().message;
  };
  CameraModel c = distorted_camera();
  c.width_px = 0;
  expect_bad(c, "width 0");
  c = distorted_camera();
  c.height_px = kMaxSensorHeightPx + 1;
  expect_bad(c, "height");
  c = distorted_camera();
  c.fx_px = -1.0;
  expect_bad(c, "fx");
  c = distorted_camera();
  c.fy_px = NAN;
  expect_bad(c, "fy");
  c = distorted_camera();
  c.cx_px = 1200.0;
  expect_bad(c, "cx 1200");
  c = distorted_camera();
  c.cy_px = -3.0;
  expect_bad(c, "cy");
  c = distorted_camera();
  c.distortion[3] = INFINITY;
  expect_bad(c, "p2");
  c = distorted_camera();
  c.line_time_s = 1e-2;
  expect_bad(c, "line_time_s");
  c = distorted_camera();
  c.exposure_s = 0.0;
  expect_bad(c, "exposure_s");
}

TEST(MountValidate, AcceptsARotationAndRejectsBadOnes) {
  Mount m;
  m.rotation = Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.2);
  EXPECT_TRUE(validate(m).ok());

  Mount scaled = m;
  scaled.rotation *= 1.01;
  EXPECT_FALSE(validate(scaled).ok());

  Mount reflected = m;
  reflected.rotation.col(0) *= -1.0;
  const Status s = validate(reflected);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("determinant"), std::string::npos);

  Mount nan = m;
  nan.translation_m.x() = NAN;
  EXPECT_FALSE(validate(nan).ok());

  Mount far = m;
  far.translation_m = Eigen::Vector3d(100.0, 0.0, 0.0);
  EXPECT_FALSE(validate(far).ok());
}

}  // namespace
}  // namespace vlp
