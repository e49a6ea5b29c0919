#include "calibration/placement.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "core/solver_common.h"

namespace vlp::calibration {
namespace {

CameraModel camera(bool distorted) {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = 29e-6;
  c.exposure_s = 50e-6;
  if (distorted) c.distortion = {-0.12, 0.05, 0.001, -0.0005, 0.0};
  return c;
}

Mount upward() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.20);
  return m;
}

TEST(Placement, PrincipalPointLooksStraightUp) {
  const ViewRay ray = view_ray(camera(false), upward(), Pose2{1.0, 2.0, 0.0, 0.0}, 1023.5, 767.5);
  auto p = intersect_ceiling(ray, 2.7);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_NEAR((p->position_m - Eigen::Vector3d(1.05, 2.0, 2.7)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(p->depth_m, 2.5, 1e-12);
}

TEST(Placement, ImageXIsForwardAndYawTurnsIt) {
  // normalized x = 0.2 at 2.5 m depth is 0.5 m along base_link x; a yaw of
  // 90 degrees turns base_link x (and the mount offset) onto map +y.
  const CameraModel cam = camera(false);
  const ViewRay ray = view_ray(cam, upward(), Pose2{1.0, 2.0, 0.0, std::numbers::pi / 2}, cam.cx_px + 0.2 * cam.fx_px,
                               cam.cy_px);
  auto p = intersect_ceiling(ray, 2.7);
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR((p->position_m - Eigen::Vector3d(1.0, 2.55, 2.7)).norm(), 0.0, 1e-9);
}

TEST(Placement, DiscSizeGivesDepthStraightAbove) {
  // An undistorted disc parallel to the image plane images at f D / Z.
  const CameraModel cam = camera(false);
  const ViewRay ray = view_ray(cam, upward(), Pose2{}, cam.cx_px, cam.cy_px);
  const double diameter_px = cam.fx_px * 0.15 / 2.53;
  auto z = depth_from_disc_size(cam, upward(), ray, diameter_px, 0.15);
  ASSERT_TRUE(z.ok()) << z.error().message;
  EXPECT_NEAR(*z, 2.53, 1e-9);
  auto d = disc_diameter_at_depth(cam, upward(), ray, diameter_px, 2.53);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(*d, 0.15, 1e-12);
}

// The general case through the core's forward model: a tilted mount, lens
// distortion and a yaw; placing what the camera would see gives the LED back.
TEST(Placement, TiltedMountDistortedLensRoundTrip) {
  const CameraModel cam = camera(true);
  Mount mount;
  mount.rotation = Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                   Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  mount.translation_m = Eigen::Vector3d(0.10, -0.03, 0.35);
  const Pose2 pose{3.2, -1.1, 0.02, 0.52};
  for (const Eigen::Vector3d& led_xyz : {Eigen::Vector3d(3.9, -0.6, 2.81), Eigen::Vector3d(2.7, -1.9, 3.4),
                                         Eigen::Vector3d(3.35, -1.05, 2.6)}) {
    Led led;
    led.id = 1;
    led.frequency_hz = 2000.0;
    led.position_m = led_xyz;
    led.diameter_m = 0.2;
    auto seen = predict_observation(cam, mount, pose, led);
    ASSERT_TRUE(seen.has_value());
    const ViewRay ray = view_ray(cam, mount, pose, seen->centre_px.x(), seen->centre_px.y());

    auto by_height = intersect_ceiling(ray, led_xyz.z());
    ASSERT_TRUE(by_height.ok()) << by_height.error().message;
    EXPECT_LT((by_height->position_m - led_xyz).norm(), 1e-6) << led_xyz.transpose();
    EXPECT_NEAR(by_height->depth_m, seen->p_cam.z(), 1e-6);

    auto depth = depth_from_disc_size(cam, mount, ray, seen->diameter_px, led.diameter_m);
    ASSERT_TRUE(depth.ok()) << depth.error().message;
    EXPECT_LT((point_at_depth(ray, *depth) - led_xyz).norm(), 1e-6) << led_xyz.transpose();
    auto diameter = disc_diameter_at_depth(cam, mount, ray, seen->diameter_px, seen->p_cam.z());
    ASSERT_TRUE(diameter.ok());
    EXPECT_NEAR(*diameter, led.diameter_m, 1e-9);
  }
}

TEST(Placement, RefusesImpossibleGeometry) {
  const CameraModel cam = camera(false);
  const ViewRay ray = view_ray(cam, upward(), Pose2{}, cam.cx_px, cam.cy_px);
  auto below = intersect_ceiling(ray, 0.1);  // the camera is at 0.2 m
  ASSERT_FALSE(below.ok());
  EXPECT_NE(below.error().message.find("0.1"), std::string::npos);
  EXPECT_FALSE(depth_from_disc_size(cam, upward(), ray, 0.0, 0.15).ok());
  EXPECT_FALSE(depth_from_disc_size(cam, upward(), ray, 50.0, -1.0).ok());
  // A camera on its side sees the horizontal ceiling edge-on along its axis.
  Mount side;
  side.rotation = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const ViewRay flat = view_ray(cam, side, Pose2{}, cam.cx_px, cam.cy_px);
  EXPECT_FALSE(intersect_ceiling(flat, 2.7).ok());
  EXPECT_FALSE(depth_from_disc_size(cam, side, flat, 50.0, 0.15).ok());
}

}  // namespace
}  // namespace vlp::calibration
