#include "sim/frame_renderer.h"

#include <cmath>
#include <numbers>
#include <utility>

#include <gtest/gtest.h>

#include "sim/camera_pose.h"
#include "sim/on_fraction.h"

namespace vlp::sim {
namespace {

CameraModel small_camera() {
  CameraModel c;
  c.width_px = 320;
  c.height_px = 240;
  c.fx_px = c.fy_px = 300.0;
  c.cx_px = 159.5;
  c.cy_px = 119.5;
  c.line_time_s = 20e-6;
  c.exposure_s = 50e-6;
  return c;
}

Mount robot_mount() {
  Mount m;
  m.translation_m = Eigen::Vector3d(0.05, 0.0, 0.2);
  return m;
}

// No noise, no background, no vignetting: pixel values are the light alone.
OpticsParams clean_optics(double blur_sigma_px) {
  OpticsParams o;
  o.blur_sigma_px = blur_sigma_px;
  o.vignetting_strength = 0.0;
  o.background_dn = 0.0;
  o.gain_dn_per_electron = 0.0;
  o.read_noise_dn = 0.0;
  return o;
}

LightSource disc(double x, double y, double diameter_m, double peak_dn = 200.0) {
  LightSource l;
  l.centre_m = Eigen::Vector3d(x, y, 2.73);
  l.diameter_m = diameter_m;
  l.peak_dn = peak_dn;
  return l;
}

Trajectory standing(const Pose2& pose) {
  auto t = TrajectoryBuilder(pose).hold(1.0).build();
  EXPECT_TRUE(t.ok());
  return *t;
}

std::shared_ptr<const SceneRenderer> make_renderer(RenderScene scene, std::uint64_t seed = 7) {
  auto r = SceneRenderer::create(std::move(scene), seed);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return *r;
}

Eigen::Vector2d analytic_pixel(const CameraModel& cam, const Mount& mount, const Pose2& pose,
                               const Eigen::Vector3d& point) {
  const CameraPose cp = camera_pose_in_map(pose, mount);
  return *project(cam, cp.rotation.transpose() * (point - cp.translation_m));
}

TEST(FrameRenderer, DiscCentroidAndSizeMatchTheProjection) {
  const Pose2 pose{0.3, -0.2, 0.0, 0.4};
  RenderScene scene{small_camera(), robot_mount(), clean_optics(0.8), {disc(0.6, 0.1, 0.3)}, standing(pose)};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  renderer->render(0.2, 1, scratch, frame);

  double sum = 0.0, su = 0.0, sv = 0.0;
  for (int v = 0; v < frame.image.height_px; ++v)
    for (int u = 0; u < frame.image.width_px; ++u) {
      const double value = frame.image.at(u, v);
      sum += value;
      su += value * u;
      sv += value * v;
    }
  const Eigen::Vector2d expected = analytic_pixel(scene.camera, scene.mount, pose, scene.lights[0].centre_m);
  EXPECT_NEAR(su / sum, expected.x(), 0.02);
  EXPECT_NEAR(sv / sum, expected.y(), 0.02);
  // Area of the disc in pixels: the light is spread by the blur, not lost.
  const double depth_m = 2.73 - 0.2;
  const double diameter_px = 0.3 * 300.0 / depth_m;
  const double measured_diameter_px = 2.0 * std::sqrt(sum / 200.0 / std::numbers::pi);
  EXPECT_NEAR(measured_diameter_px, diameter_px, 0.1);
  ASSERT_EQ(frame.lights.size(), 1u);
  EXPECT_TRUE(frame.lights[0].fully_in_view);
}

TEST(FrameRenderer, RowsCarryTheExactOnFraction) {
  const Pose2 pose{0.0, 0.0, 0.0, 0.0};
  LightSource led = disc(0.05, 0.0, 0.4);
  led.modulation = SquareWave{2500.0, 1.234e-4};
  RenderScene scene{small_camera(), robot_mount(), clean_optics(0.0), {led}, standing(pose)};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  const double t0 = 0.3;
  renderer->render(t0, 1, scratch, frame);
  const Eigen::Vector2d c = analytic_pixel(scene.camera, scene.mount, pose, led.centre_m);
  const int u = static_cast<int>(std::lround(c.x()));
  const double radius_px = 0.2 * 300.0 / 2.53;
  int partial_rows = 0;
  for (int v = static_cast<int>(c.y() - radius_px + 3); v < c.y() + radius_px - 3; ++v) {
    const double fraction = on_fraction(*led.modulation, t0 + v * 20e-6, 50e-6);
    EXPECT_EQ(frame.image.at(u, v), std::lround(200.0 * fraction)) << "row " << v;
    if (fraction > 0.01 && fraction < 0.99) ++partial_rows;
  }
  EXPECT_GT(partial_rows, 4);  // the window straddles edges on some rows
}

TEST(FrameRenderer, RollingShutterSkewFollowsThePoseAtEachRow) {
  CameraModel cam = small_camera();
  cam.line_time_s = 1e-3;  // a slow readout makes the skew tens of pixels
  TrajectoryBuilder b(Pose2{-0.5, 0.0, 0.0, 0.0});
  b.change_speed(0.8, 0.5).straight(2.0);
  auto traj = b.build();
  ASSERT_TRUE(traj.ok());
  RenderScene scene{cam, robot_mount(), clean_optics(0.0), {disc(0.1, 0.0, 0.5)}, *traj};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  const double t0 = 0.6;  // at constant speed
  renderer->render(t0, 1, scratch, frame);

  int rows_checked = 0;
  double first_u = 0.0, last_u = 0.0, first_expected_u = 0.0, last_expected_u = 0.0;
  for (int v = 0; v < cam.height_px; ++v) {
    double sum = 0.0, su = 0.0;
    for (int u = 0; u < cam.width_px; ++u) {
      sum += frame.image.at(u, v);
      su += frame.image.at(u, v) * static_cast<double>(u);
    }
    if (sum < 200.0 * 8) continue;  // chords shorter than 8 px are dominated by rounding
    const Pose2 at_row = traj->pose_at(t0 + cam.row_mid_exposure_s(v));
    const Eigen::Vector2d expected = analytic_pixel(cam, scene.mount, at_row, scene.lights[0].centre_m);
    // Chord ends are anti-aliased over 1 px and rounded to 8 bits.
    EXPECT_NEAR(su / sum, expected.x(), 0.08) << "row " << v;
    if (rows_checked == 0) {
      first_u = su / sum;
      first_expected_u = expected.x();
    }
    last_u = su / sum;
    last_expected_u = expected.x();
    ++rows_checked;
  }
  EXPECT_GT(rows_checked, 30);
  // Driving forward (+x = image +u) moves the LED towards -u as rows go
  // down: 0.8 m/s over the disc's ~60 rows of 1 ms is ~5.7 px at 2.53 m.
  EXPECT_LT(last_u - first_u, -4.0);
  EXPECT_NEAR(last_u - first_u, last_expected_u - first_expected_u, 0.1);
}

TEST(FrameRenderer, CutOffAtTheSensorEdge) {
  const Pose2 pose{0.0, 0.0, 0.0, 0.0};
  // 1.25 m ahead of the camera at 2.53 m is u = 308 px: the disc (36 px) crosses u = 319.
  RenderScene scene{small_camera(), robot_mount(), clean_optics(0.8), {disc(1.3, 0.0, 0.3)}, standing(pose)};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  renderer->render(0.1, 1, scratch, frame);
  ASSERT_EQ(frame.lights.size(), 1u);
  EXPECT_FALSE(frame.lights[0].fully_in_view);
  const Roi& box = frame.lights[0].box;
  EXPECT_EQ(box.x_px + box.width_px, 320);
  const int v = static_cast<int>(std::lround(analytic_pixel(scene.camera, scene.mount, pose, scene.lights[0].centre_m).y()));
  // The disc continues past the edge: the last column is fully lit, not
  // darkened by blurring against an imagined dark border.
  EXPECT_NEAR(frame.image.at(319, v), 200, 1);
}

TEST(FrameRenderer, VignettingIsCosFourth) {
  OpticsParams optics = clean_optics(0.0);
  optics.vignetting_strength = 1.0;
  LightSource ceiling;  // one lamp covering the whole view
  ceiling.shape = LightShape::kRectangle;
  ceiling.centre_m = Eigen::Vector3d(0.0, 0.0, 2.73);
  ceiling.length_m = ceiling.width_m = 10.0;
  ceiling.peak_dn = 200.0;
  RenderScene scene{small_camera(), Mount{}, optics, {ceiling}, standing(Pose2{})};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  renderer->render(0.1, 1, scratch, frame);
  const double xn = -159.5 / 300.0, yn = -119.5 / 300.0;
  EXPECT_NEAR(frame.image.at(0, 0), 200.0 / std::pow(1.0 + xn * xn + yn * yn, 2.0), 0.51);
  EXPECT_NEAR(frame.image.at(160, 120), 200.0, 0.51);
}

TEST(FrameRenderer, NoiseHasShotAndReadVariance) {
  OpticsParams optics = clean_optics(0.0);
  optics.background_dn = 10.0;
  optics.gain_dn_per_electron = 0.5;
  optics.read_noise_dn = 1.5;
  LightSource ceiling;
  ceiling.shape = LightShape::kRectangle;
  ceiling.centre_m = Eigen::Vector3d(0.0, 0.0, 2.73);
  ceiling.length_m = ceiling.width_m = 10.0;
  ceiling.peak_dn = 90.0;
  RenderScene scene{small_camera(), Mount{}, optics, {ceiling}, standing(Pose2{})};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  renderer->render(0.1, 3, scratch, frame);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = 100; v < 140; ++v)
    for (int u = 140; u < 180; ++u) {
      const double x = frame.image.at(u, v);
      sum += x;
      sum2 += x * x;
      ++n;
    }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 100.0, 0.3);
  const double expected_var = 0.5 * 100.0 + 1.5 * 1.5 + 1.0 / 12.0;  // + quantisation
  EXPECT_NEAR(var, expected_var, 0.1 * expected_var);
}

// Gamma and ambient light against their definitions: the ambient adds
// ambient_fraction * 255 DN to the background, and an 8-bit value is
// 255 (s / 255)^(1 / gamma) of the linear signal s, noise included.
TEST(FrameRenderer, AmbientLightAndGammaEncodeTheLinearSignal) {
  OpticsParams optics = clean_optics(0.0);
  optics.background_dn = 3.0;
  optics.ambient_fraction = 0.02;
  LightSource lamp;  // covers the image's left half
  lamp.shape = LightShape::kRectangle;
  lamp.centre_m = Eigen::Vector3d(0.0, 2.5, 2.73);
  lamp.length_m = lamp.width_m = 5.0;
  lamp.peak_dn = 100.0;
  RenderScene scene{small_camera(), Mount{}, optics, {lamp}, standing(Pose2{})};
  RenderScratch scratch;
  RenderedFrame linear, encoded;
  make_renderer(scene)->render(0.1, 1, scratch, linear);
  scene.optics.gamma = 2.2;
  make_renderer(scene)->render(0.1, 1, scratch, encoded);
  const double background = 3.0 + 0.02 * 255.0;  // 8.1 DN
  const double lit = background + 100.0;
  auto encode = [](double s) { return 255.0 * std::pow(s / 255.0, 1.0 / 2.2); };
  // The camera looks up: the lamp at the robot's left (+y) fills the
  // image's bottom rows.
  EXPECT_NEAR(linear.image.at(160, 230), lit, 0.51);
  EXPECT_NEAR(linear.image.at(160, 10), background, 0.51);
  EXPECT_NEAR(encoded.image.at(160, 230), encode(lit), 0.51);
  EXPECT_NEAR(encoded.image.at(160, 10), encode(background), 0.51);

  // Noise is added before the encoding: its spread shrinks by the curve's
  // slope at bright levels (here 0.52) and grows at dark ones (2.4 at 8 DN).
  scene.optics.read_noise_dn = 2.0;
  make_renderer(scene)->render(0.1, 5, scratch, encoded);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = 0; v < 40; ++v)
    for (int u = 0; u < 320; ++u) {
      const double x = encoded.image.at(u, v);
      sum += x;
      sum2 += x * x;
      ++n;
    }
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  const double slope = encode(background) / (2.2 * background);
  EXPECT_NEAR(sd, 2.0 * slope, 0.15 * 2.0 * slope);

  scene.optics.gamma = 0.1;
  EXPECT_FALSE(SceneRenderer::create(scene, 1).ok());
  scene.optics.gamma = 2.2;
  scene.optics.ambient_fraction = 1.5;
  EXPECT_FALSE(SceneRenderer::create(scene, 1).ok());
}

TEST(FrameRenderer, SameSeedSameBytesOtherSeedOtherNoise) {
  RenderScene scene{small_camera(), robot_mount(), OpticsParams{}, {disc(0.3, 0.1, 0.2)}, standing(Pose2{})};
  auto renderer = make_renderer(scene, 11);
  RenderScratch scratch_a, scratch_b;
  RenderedFrame a, b, c;
  renderer->render(0.2, 42, scratch_a, a);
  renderer->render(0.2, 42, scratch_b, b);
  renderer->render(0.2, 43, scratch_a, c);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  EXPECT_NE(a.image.pixels, c.image.pixels);
  // Rendering again with the same scratch gives the same bytes (the scratch
  // is left clean).
  renderer->render(0.2, 42, scratch_a, c);
  EXPECT_EQ(a.image.pixels, c.image.pixels);
}

// A bare LED under the point-spread wing: the halo's level at each pixel
// of the rows and columns through the centre, and its 1/e length.
struct WingSample {
  double level_at_20_px = 0.0;  // DN, from the fit below
  double length_px = 0.0;
};

WingSample sample_wing(const CameraModel& cam, const LightSource& led, const PsfWing& wing) {
  const Pose2 pose{0.0, 0.0, 0.0, 0.0};
  OpticsParams optics = clean_optics(0.8);
  optics.psf_wing = wing;
  RenderScene scene{cam, robot_mount(), optics, {led}, standing(pose)};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  renderer->render(0.2, 1, scratch, frame);
  const Eigen::Vector2d c = analytic_pixel(scene.camera, scene.mount, pose, led.centre_m);
  const CameraPose cp = camera_pose_in_map(pose, scene.mount);
  const double depth_m = (cp.rotation.transpose() * (led.centre_m - cp.translation_m)).z();
  const double radius_px = cam.fx_px * 0.5 * led.diameter_m / depth_m;
  // Least squares of log(level) on r over the pixels 15-35 px out along the
  // centre's row and column, each checked against the analytic wing; the
  // fit's level at 20 px may lie above full scale.
  double n = 0.0, sr = 0.0, sl = 0.0, srr = 0.0, srl = 0.0;
  const int u0 = static_cast<int>(std::lround(c.x())), v0 = static_cast<int>(std::lround(c.y()));
  for (int k = -35; k <= 35; ++k) {
    for (const auto& [u, v] : {std::pair{u0 + k, v0}, std::pair{u0, v0 + k}}) {
      const double r = std::hypot(u - c.x(), v - c.y());
      if (r < 15.0 || r > 35.0) continue;
      const double expected = psf_wing_dn(wing, led.peak_dn, radius_px, r);
      // Clipped pixels, and faint ones where 8-bit rounding dominates, say
      // nothing of the level.
      if (expected > 250.0 || expected < 5.0) continue;
      const double got = frame.image.at(u, v);
      EXPECT_NEAR(got, expected, 0.5 + 0.01 * expected) << "pixel " << u << ", " << v;
      n += 1.0;
      sr += r;
      sl += std::log(got);
      srr += r * r;
      srl += r * std::log(got);
    }
  }
  EXPECT_GE(n, 20.0);
  const double slope = (n * srl - sr * sl) / (n * srr - sr * sr);
  const double intercept = (sl - slope * sr) / n;
  return WingSample{std::exp(intercept + 20.0 * slope), -1.0 / slope};
}

TEST(FrameRenderer, PsfWingIsSizedByTheSensorAndHoldsTheEmittersLight) {
  // A 4 cm disc at 200000 DN under a 10 % wing of 8 px: ~100 DN at 20 px.
  const PsfWing wing{0.1, 8.0};
  const LightSource led = disc(0.05, 0.0, 0.04, 200000.0);
  const WingSample base = sample_wing(small_camera(), led, wing);
  EXPECT_NEAR(base.length_px, 8.0, 0.2);
  EXPECT_GT(base.level_at_20_px, 50.0);
  // The emitter's image of radius R spreads like a point of its flux times
  // (2 l / R) I1(R / l) (frame_renderer.h).
  auto extended = [&](double radius_px) {
    const double x = radius_px / wing.length_px;
    return 2.0 * std::cyl_bessel_i(1.0, x) / x;
  };
  const double radius_px = 300.0 * 0.02 / 2.53;
  // Twice the focal length (and the sensor): the wing stays 8 px long,
  // and at 20 px from the centre it is four times as bright, since the
  // emitter's image now holds four times the pixels at the same level.
  CameraModel tele = small_camera();
  tele.width_px *= 2;
  tele.height_px *= 2;
  tele.fx_px *= 2.0;
  tele.fy_px *= 2.0;
  tele.cx_px = 0.5 * (tele.width_px - 1);
  tele.cy_px = 0.5 * (tele.height_px - 1);
  const WingSample twice = sample_wing(tele, led, wing);
  EXPECT_NEAR(twice.length_px, 8.0, 0.2);
  EXPECT_NEAR(twice.level_at_20_px / base.level_at_20_px,
              4.0 * extended(2.0 * radius_px) / extended(radius_px), 0.05);
  // The LED 1.5 m nearer (1.03 m from the camera, not 2.53): again the
  // same length, the level up by the square of the distances' ratio.
  LightSource near = led;
  near.centre_m.z() -= 1.5;
  const WingSample nearer = sample_wing(small_camera(), near, wing);
  EXPECT_NEAR(nearer.length_px, 8.0, 0.2);
  const double ratio = 2.53 / 1.03;
  EXPECT_NEAR(nearer.level_at_20_px / base.level_at_20_px,
              ratio * ratio * extended(ratio * radius_px) / extended(radius_px), 0.08);
}

TEST(FrameRenderer, PsfWingIsRecordedRowByRow) {
  // The wing is light the row received during its exposure: rows whose
  // window the LED was off for hold none of it, however bright the rows
  // beside them (no blur mixes them in).
  const Pose2 pose{0.0, 0.0, 0.0, 0.0};
  LightSource led = disc(0.05, 0.0, 0.04, 200000.0);
  led.modulation = SquareWave{1000.0, 0.0};  // 50 rows per period, 2.5 rows of exposure
  OpticsParams optics = clean_optics(0.8);
  optics.psf_wing = PsfWing{0.1, 8.0};
  RenderScene scene{small_camera(), robot_mount(), optics, {led}, standing(pose)};
  auto renderer = make_renderer(scene);
  RenderScratch scratch;
  RenderedFrame frame;
  const double t0 = 0.2;
  renderer->render(t0, 1, scratch, frame);
  const Eigen::Vector2d c = analytic_pixel(scene.camera, scene.mount, pose, led.centre_m);
  const int u = static_cast<int>(std::lround(c.x())) + 12;  // in the wing, clear of the blurred disc
  int dark_rows = 0, lit_rows = 0;
  for (int v = static_cast<int>(c.y()) - 30; v <= static_cast<int>(c.y()) + 30; ++v) {
    const double fraction = on_fraction(*led.modulation, t0 + v * 20e-6, 50e-6);
    const double r = std::hypot(u - c.x(), v - c.y());
    const double expected = fraction * psf_wing_dn(scene.optics.psf_wing, led.peak_dn, 300.0 * 0.02 / 2.53, r);
    EXPECT_NEAR(frame.image.at(u, v), expected, 0.5 + 0.01 * expected) << "row " << v;
    if (fraction == 0.0) ++dark_rows;
    if (fraction == 1.0 && expected > 20.0) ++lit_rows;
  }
  EXPECT_GT(dark_rows, 10);
  EXPECT_GT(lit_rows, 5);
}

TEST(FrameRenderer, RejectsInvalidScenes) {
  RenderScene scene{small_camera(), robot_mount(), OpticsParams{}, {disc(0.3, 0.1, -1.0)}, standing(Pose2{})};
  auto r = SceneRenderer::create(scene, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("light 0"), std::string::npos);
  RenderScene winged{small_camera(), robot_mount(), OpticsParams{}, {}, standing(Pose2{})};
  winged.optics.psf_wing.fraction = 0.7;
  r = SceneRenderer::create(winged, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("psf_wing.fraction"), std::string::npos);
  scene.lights.clear();
  scene.camera.fx_px = -1.0;
  EXPECT_FALSE(SceneRenderer::create(scene, 1).ok());
}

}  // namespace
}  // namespace vlp::sim
