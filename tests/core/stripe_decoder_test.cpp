// The decoder against analytic truth: discs rendered by synthetic_disc.h
// with exact partial-row exposure, blur and noise.

#include "core/stripe_decoder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/disc_fit.h"
#include "core/stripe_period.h"
#include "tests/core/synthetic_disc.h"

namespace vlp {
namespace {

using testing::SyntheticDisc;
using testing::SyntheticScene;
using testing::SyntheticStrip;

CameraModel camera_for(const SyntheticScene& scene) {
  CameraModel c;
  c.width_px = scene.sensor_width_px;
  c.height_px = scene.sensor_height_px;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = scene.line_time_s;
  c.exposure_s = scene.exposure_s;
  return c;
}

struct Decoded {
  std::vector<Detection> detections;
  Roi roi;
};

// Renders the scene in a square crop of side `size` whose centre is at
// (cx, cy) rounded, and decodes it.
Decoded render_and_decode(const SyntheticScene& scene, int x0, int y0, int w, int h,
                          const StripeDecoderConfig& config = {}) {
  const GrayImage img = testing::render(scene, x0, y0, w, h);
  const Roi roi{x0, y0, w, h};
  Expected<std::vector<Detection>> r = decode_crop(img.view(), roi, camera_for(scene), config);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return Decoded{r.ok() ? *r : std::vector<Detection>{}, roi};
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(q * (v.size() - 1) + 0.5)));
  return v[i];
}

// The frequencies of the calibration paper's Table 1 (29 us line time).
constexpr double kTable1Hz[] = {1565.4, 2025.8, 2869.9, 4919.8};

TEST(StripePeriod, PureSinusoidProfileGivesItsPeriod) {
  for (double period : {3.1, 6.9, 12.0, 22.4}) {
    RowProfile p;
    p.row_offset = 100;
    for (int i = 0; i < 140; ++i) {
      p.value.push_back(50.0 + 30.0 * std::cos(2.0 * std::numbers::pi * i / period + 0.3) + 0.01 * i);
      p.weight.push_back(1.0);
    }
    const Expected<PeriodEstimate> e = estimate_period(p);
    ASSERT_TRUE(e.ok()) << e.error().message;
    EXPECT_NEAR(e->period_rows, period, 1e-6 * period);
    EXPECT_GT(e->periodicity, 0.999);
    EXPECT_NEAR(e->modulation_depth, 60.0 / 50.0, 0.05);
  }
}

// A 50 %-duty LED's rows (exact partial exposure, 40 us at 20 us a row)
// over `span` rows of a `period`-row wave starting at `phase` of it.
RowProfile square_wave_profile(double period, int span, double phase) {
  RowProfile p;
  const double line_s = 20e-6, f = 1.0 / (period * line_s);
  for (int i = 0; i < span; ++i) {
    p.value.push_back(180.0 * testing::on_fraction((i + phase * period) * line_s, 40e-6, f));
    p.weight.push_back(50.0);
  }
  return p;
}

// Issue 12's low frequencies: over 1.6-2.2 periods the edges give the
// period exactly and the fit agrees with them to within a few per cent,
// whatever the phase.
TEST(StripePeriod, FewPeriodsAgreeWithTheStripesEdges) {
  const double period = 33.3;
  for (const double periods : {1.65, 1.8, 2.0, 2.2}) {
    for (int k = 0; k < 16; ++k) {
      const RowProfile p = square_wave_profile(period, static_cast<int>(periods * period), k / 16.0);
      const Expected<PeriodEstimate> e = estimate_period(p);
      ASSERT_TRUE(e.ok()) << e.error().message;
      ASSERT_GE(e->transitions, 3) << periods << " periods, phase " << k;
      EXPECT_NEAR(e->transition_period_rows, period, 0.005 * period) << periods << " periods, phase " << k;
      EXPECT_TRUE(e->transitions_agree) << periods << " periods, phase " << k << ": " << e->period_rows;
      EXPECT_NEAR(e->period_rows, period, kMaxTransitionMismatchFewPeriods * period) << periods << ", " << k;
    }
  }
}

// Over 1.35 periods the fit settles up to 25 % short of the period: that
// must never come out as an agreed period.
TEST(StripePeriod, UnderOneAndAHalfPeriodsNoPeriodIsAgreed) {
  const double period = 33.3;
  for (int k = 0; k < 32; ++k) {
    const Expected<PeriodEstimate> e = estimate_period(square_wave_profile(period, 45, k / 32.0));
    if (!e.ok()) continue;
    if (e->transitions_agree) {
      EXPECT_NEAR(e->period_rows, period, kMaxTransitionMismatchFewPeriods * period) << "phase " << k;
    }
  }
}

TEST(StripePeriod, FlatProfileIsNotPeriodic) {
  RowProfile p;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int i = 0; i < 120; ++i) {
    p.value.push_back(100.0 + 0.05 * i + noise(rng));
    p.weight.push_back(1.0);
  }
  const Expected<PeriodEstimate> e = estimate_period(p);
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_LT(e->periodicity, 0.5);
  EXPECT_LT(e->modulation_depth, 0.05);
}

TEST(StripePeriod, RejectsMalformedProfiles) {
  RowProfile p;
  p.value = {1.0, 2.0};
  p.weight = {1.0};
  EXPECT_EQ(estimate_period(p).error().code, ErrorCode::kInvalidArgument);
  p.weight = {1.0, std::nan("")};
  EXPECT_EQ(estimate_period(p).error().code, ErrorCode::kInvalidArgument);
  p.weight = {1.0, 1.0};
  EXPECT_EQ(estimate_period(p).error().code, ErrorCode::kNoSolution);
}

TEST(CircleFit, ExactPointsGiveExactCircle) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 40; ++i) {
    const double a = 0.3 + 2.0 * i / 40.0;  // a partial arc
    pts.emplace_back(12.25 + 50.5 * std::cos(a), -7.5 + 50.5 * std::sin(a));
  }
  const Expected<CircleFit> f = fit_circle(pts);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_NEAR(f->cx_px, 12.25, 1e-9);
  EXPECT_NEAR(f->cy_px, -7.5, 1e-9);
  EXPECT_NEAR(f->radius_px, 50.5, 1e-9);
}

TEST(CircleFit, RejectsTooFewAndCollinearPoints) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_EQ(fit_circle(pts).error().code, ErrorCode::kInvalidArgument);
  for (int i = 3; i < 10; ++i) pts.emplace_back(i, i);
  EXPECT_FALSE(fit_circle(pts).ok());
}

// The rows' edges of a strip light cut by the image corner: two parallel,
// slanted lines with sub-pixel noise. The circle through them runs off to
// millions of pixels (issue 12: v = -4.79e6 px); that is no circle.
TEST(CircleFit, TwoParallelLinesAreNoCircle) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<Eigen::Vector2d> pts;
  for (int y = 0; y < 40; ++y) {
    const double left = 220.0 - 4.4 * y;  // about 13 degrees from the rows
    pts.emplace_back(left + noise(rng), y);
    pts.emplace_back(left + 30.0 + noise(rng), y);
  }
  const Expected<CircleFit> f = fit_circle(pts);
  ASSERT_FALSE(f.ok()) << "circle at (" << f->cx_px << ", " << f->cy_px << ") radius " << f->radius_px;
  EXPECT_EQ(f.error().code, ErrorCode::kNoSolution);
}

// A 2-degree arc of a 5000 px circle: the points fix no radius to speak of.
TEST(CircleFit, ArcTooFlatForItsRadiusIsRefused) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 30; ++i) {
    const double a = (-1.0 + 2.0 * i / 29.0) * std::numbers::pi / 180.0;
    pts.emplace_back(5000.0 * std::sin(a), 5000.0 * (1.0 - std::cos(a)));
  }
  EXPECT_FALSE(fit_circle(pts).ok());
  // A quarter of a 60 px disc's edge is still a circle.
  pts.clear();
  for (int i = 0; i < 30; ++i) {
    const double a = 0.5 * std::numbers::pi * i / 29.0;
    pts.emplace_back(30.0 * std::cos(a), 30.0 * std::sin(a));
  }
  const Expected<CircleFit> f = fit_circle(pts);
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_NEAR(f->radius_px, 30.0, 1e-9);
}

// A 100-160 px disc with blur and noise: centre and diameter against truth,
// over random sub-pixel positions, frequencies and phases.
TEST(StripeDecoder, CentreAndDiameterAreUnbiasedUnderBlurAndNoise) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> du, dv, dd;
  for (int trial = 0; trial < 60; ++trial) {
    SyntheticScene s;
    s.blur_sigma_px = 0.6 + 0.8 * uni(rng);
    s.noise_sigma = 2.0;
    s.seed = static_cast<std::uint32_t>(trial + 1);
    SyntheticDisc d;
    d.diameter_px = 100.0 + 60.0 * uni(rng);
    d.cx_px = 700.0 + 10.0 * uni(rng);
    d.cy_px = 500.0 + 10.0 * uni(rng);
    d.frequency_hz = 1500.0 + 3500.0 * uni(rng);
    d.phase_s = uni(rng) / d.frequency_hz;
    d.amplitude = 140.0 + 60.0 * uni(rng);
    s.discs.push_back(d);
    const int size = static_cast<int>(d.diameter_px) + 30;
    const int x0 = static_cast<int>(d.cx_px) - size / 2, y0 = static_cast<int>(d.cy_px) - size / 2;
    const Decoded r = render_and_decode(s, x0, y0, size, size);
    ASSERT_EQ(r.detections.size(), 1u) << "trial " << trial;
    const Detection& det = r.detections[0];
    ASSERT_EQ(det.kind, LightKind::kModulated) << "trial " << trial;
    du.push_back(det.u_px - d.cx_px);
    dv.push_back(det.v_px - d.cy_px);
    dd.push_back(det.diameter_px - d.diameter_px);
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return s / v.size();
  };
  auto max_abs = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  };
  std::printf("centre u: mean %+.4f max %.4f px; v: mean %+.4f max %.4f px; diameter: mean %+.4f max %.4f px\n",
              mean(du), max_abs(du), mean(dv), max_abs(dv), mean(dd), max_abs(dd));
  EXPECT_LT(std::abs(mean(du)), 0.02);
  EXPECT_LT(std::abs(mean(dv)), 0.02);
  EXPECT_LT(std::abs(mean(dd)), 0.05);
  EXPECT_LT(max_abs(du), 0.1);
  EXPECT_LT(max_abs(dv), 0.1);
  EXPECT_LT(max_abs(dd), 0.2);
}


// The ID targets: frequency error median <= 5 Hz, p90 <= 10 Hz from
// 1.5 to 5 kHz at a 29 us line time, the Table 1 frequencies included, on
// a robot moving at 0.5 m/s (~450 px/s of image motion at 2.5 m).
TEST(StripeDecoder, FrequencyErrorMeetsTargetsWhileMoving) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> errors, table1_errors;
  std::vector<double> frequencies(std::begin(kTable1Hz), std::end(kTable1Hz));
  for (int i = 0; i < 16; ++i) frequencies.push_back(1500.0 + 3500.0 * uni(rng));
  int trial = 0;
  for (double f : frequencies) {
    for (int rep = 0; rep < 6; ++rep, ++trial) {
      SyntheticScene s;
      s.blur_sigma_px = 0.8 + 0.6 * uni(rng);
      s.noise_sigma = 3.0;
      s.seed = static_cast<std::uint32_t>(100 + trial);
      SyntheticDisc d;
      d.diameter_px = 90.0 + 70.0 * uni(rng);
      d.cx_px = 1000.0 + 20.0 * uni(rng);
      d.cy_px = 700.0 + 20.0 * uni(rng);
      d.frequency_hz = f;
      d.phase_s = uni(rng) / f;
      d.amplitude = 120.0 + 100.0 * uni(rng);
      const double heading = 2.0 * std::numbers::pi * uni(rng);
      d.vx_px_per_s = 450.0 * std::cos(heading);
      d.vy_px_per_s = 450.0 * std::sin(heading);
      s.discs.push_back(d);
      const int size = static_cast<int>(d.diameter_px) + 40;
      const Decoded r = render_and_decode(s, static_cast<int>(d.cx_px) - size / 2,
                                          static_cast<int>(d.cy_px) - size / 2, size, size);
      ASSERT_EQ(r.detections.size(), 1u);
      ASSERT_EQ(r.detections[0].kind, LightKind::kModulated) << f << " Hz";
      const double err = std::abs(r.detections[0].frequency_hz - f);
      errors.push_back(err);
      if (trial < 24) table1_errors.push_back(err);
      // The reported sigma must cover the error (4 sigma, with its floor).
      EXPECT_LT(err, 4.0 * r.detections[0].frequency_sigma_hz + 1.0) << f << " Hz";
    }
  }
  const double median = percentile(errors, 0.5), p90 = percentile(errors, 0.9);
  const double worst = percentile(errors, 1.0), table1_worst = percentile(table1_errors, 1.0);
  std::printf("frequency |error| over %zu discs: median %.2f Hz, p90 %.2f Hz, max %.2f Hz; "
              "Table 1 max %.2f Hz\n", errors.size(), median, p90, worst, table1_worst);
  EXPECT_LE(median, 5.0);
  EXPECT_LE(p90, 10.0);
  EXPECT_LE(table1_worst, 10.0);
}


SyntheticScene one_disc(double cx, double cy, double diameter, double frequency_hz) {
  SyntheticScene s;
  s.blur_sigma_px = 1.0;
  s.noise_sigma = 2.0;
  s.discs.push_back(SyntheticDisc{cx, cy, diameter, frequency_hz, 0.37e-4, 180.0});
  return s;
}

TEST(StripeDecoder, UnmodulatedDiscIsRejected) {
  const SyntheticScene s = one_disc(600.4, 400.7, 120.0, 0.0);
  const Decoded r = render_and_decode(s, 530, 330, 140, 140);
  ASSERT_EQ(r.detections.size(), 1u);
  const Detection& d = r.detections[0];
  EXPECT_EQ(d.kind, LightKind::kUnmodulated);
  EXPECT_EQ(d.frequency_hz, 0.0);
  EXPECT_EQ(d.period_rows, 0.0);
  EXPECT_LT(d.confidence, 0.5);
  // Its centre is still measured (it is a disc), for whoever wants it.
  EXPECT_NEAR(d.u_px, 600.4, 0.1);
  EXPECT_NEAR(d.v_px, 400.7, 0.1);
}

TEST(StripeDecoder, StripLightIsUnmodulated) {
  SyntheticScene s;
  s.noise_sigma = 2.0;
  s.blur_sigma_px = 1.0;
  s.strips.push_back(SyntheticStrip{420.0, 520.0, 700.0, 545.0, 170.0});
  const Decoded r = render_and_decode(s, 400, 480, 320, 100);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].kind, LightKind::kUnmodulated);
  EXPECT_EQ(r.detections[0].frequency_hz, 0.0);
}

TEST(StripeDecoder, DiscCutByTheCropIsCutOffWithoutFrequency) {
  // Left quarter of the disc outside the crop.
  const SyntheticScene s = one_disc(530.0, 400.0, 120.0, 2025.8);
  const Decoded r = render_and_decode(s, 500, 320, 120, 160);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].kind, LightKind::kCutOff);
  EXPECT_EQ(r.detections[0].frequency_hz, 0.0);
  EXPECT_GE(r.detections[0].diameter_sigma_px, 10.0);
}

// An unmodulated strip light at `angle_rad` to the rows through (x, y) of
// the sensor, `width` px across and endless along, added to `img` (a
// window at (x0, y0)) with a soft edge.
void add_slanted_strip(GrayImage& img, int x0, int y0, double x, double y, double angle_rad, double width,
                       double amplitude) {
  const double nx = -std::sin(angle_rad), ny = std::cos(angle_rad);
  for (int r = 0; r < img.height_px; ++r) {
    for (int c = 0; c < img.width_px; ++c) {
      const double across = std::abs((x0 + c - x) * nx + (y0 + r - y) * ny);
      const double v = img.at(c, r) + amplitude * testing::soft_coverage(across - 0.5 * width, 0.8);
      img.pixels[static_cast<std::size_t>(r) * static_cast<std::size_t>(img.width_px) + static_cast<std::size_t>(c)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

// Every detection is a point of its crop (so of the sensor) with a diameter
// no larger than the crop, whatever the pixels.
void expect_within_crop(const std::vector<Detection>& detections, const Roi& roi) {
  for (const Detection& d : detections) {
    EXPECT_TRUE(std::isfinite(d.u_px) && std::isfinite(d.v_px)) << d.u_px << ", " << d.v_px;
    EXPECT_GE(d.u_px, roi.x_px);
    EXPECT_LE(d.u_px, roi.x_px + roi.width_px - 1);
    EXPECT_GE(d.v_px, roi.y_px);
    EXPECT_LE(d.v_px, roi.y_px + roi.height_px - 1);
    EXPECT_GT(d.diameter_px, 0.0);
    EXPECT_LE(d.diameter_px, std::max(roi.width_px, roi.height_px));
  }
}

// Issue 12's edge-strip-moving frame: a strip across the sensor's top-left
// corner and an LED fully in view in one full frame. The strip is a light
// without an id inside the image; the LED is decoded as if alone.
TEST(StripeDecoder, StripCutByTheSensorCornerIsNoLedAndCostsTheLedNothing) {
  SyntheticScene s;
  s.sensor_width_px = 640;
  s.sensor_height_px = 512;
  s.line_time_s = 20e-6;
  s.exposure_s = 40e-6;
  s.blur_sigma_px = 1.0;
  s.noise_sigma = 1.0;
  s.background = 5.0;
  s.discs.push_back(SyntheticDisc{300.3, 320.6, 70.0, 2000.0, 0.1e-4, 180.0});
  for (const double angle_deg : {-8.0, -13.0, -20.0, -35.0, -60.0}) {
    GrayImage img = testing::render(s, 0, 0, s.sensor_width_px, s.sensor_height_px);
    add_slanted_strip(img, 0, 0, 60.0, 12.0, angle_deg * std::numbers::pi / 180.0, 14.0, 150.0);
    const Roi roi{0, 0, s.sensor_width_px, s.sensor_height_px};
    const Expected<std::vector<Detection>> r = decode_crop(img.view(), roi, camera_for(s));
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_within_crop(*r, roi);
    int leds = 0;
    for (const Detection& d : *r) {
      if (d.kind != LightKind::kModulated) continue;
      ++leds;
      EXPECT_NEAR(d.frequency_hz, 2000.0, 10.0) << angle_deg;
      EXPECT_NEAR(d.u_px, 300.3, 0.2) << angle_deg;
      EXPECT_NEAR(d.v_px, 320.6, 0.2) << angle_deg;
      EXPECT_NEAR(d.diameter_px, 70.0, 0.4) << angle_deg;
    }
    EXPECT_EQ(leds, 1) << angle_deg;
    EXPECT_EQ(r->size(), 2u) << angle_deg;  // the strip is reported, without a frequency
  }
}

// Strips at any angle and place across a crop's sides, each with a disc cut
// by the crop: never a detection outside the crop, never a frequency for a
// light the crop cuts.
TEST(StripeDecoder, LightsCutByTheCropStayInsideItWithoutFrequency) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    SyntheticScene s;
    s.blur_sigma_px = 1.0;
    s.noise_sigma = 2.0;
    const int x0 = 400, y0 = 300, w = 120 + trial % 80, h = 100 + (trial * 13) % 90;
    // A disc centred anywhere within a radius of the crop's sides.
    const double d = 40.0 + 100.0 * uni(rng);
    const int side = trial % 4;
    const double along = uni(rng);
    const double depth = (uni(rng) - 0.5) * d;
    const double cx = side == 0 ? x0 + depth : side == 1 ? x0 + w - 1 - depth : x0 + along * w;
    const double cy = side == 2 ? y0 + depth : side == 3 ? y0 + h - 1 - depth : y0 + along * h;
    s.discs.push_back(SyntheticDisc{cx, cy, d, 2025.8, 1e-4 * uni(rng), 180.0});
    GrayImage img = testing::render(s, x0, y0, w, h);
    add_slanted_strip(img, x0, y0, x0 + w * uni(rng), y0 + (uni(rng) < 0.5 ? 0.0 : h - 1.0),
                      std::numbers::pi * uni(rng), 4.0 + 30.0 * uni(rng), 120.0 + 100.0 * uni(rng));
    const Roi roi{x0, y0, w, h};
    const Expected<std::vector<Detection>> r = decode_crop(img.view(), roi, camera_for(s));
    ASSERT_TRUE(r.ok()) << r.error().message;
    expect_within_crop(*r, roi);
    for (const Detection& det : *r) {
      // Only a whole disc may carry a frequency; the disc here is cut.
      const bool whole = cx - 0.5 * d >= x0 + 2 && cx + 0.5 * d <= x0 + w - 3 && cy - 0.5 * d >= y0 + 2 &&
                         cy + 0.5 * d <= y0 + h - 3;
      if (!whole) {
        EXPECT_NE(det.kind, LightKind::kModulated) << "trial " << trial << " at " << det.u_px << ", " << det.v_px;
      }
    }
  }
}

TEST(StripeDecoder, DiscAtTheSensorEdgeIsCutOff) {
  const SyntheticScene s = one_disc(40.0, 1480.0, 120.0, 2869.9);  // also past the bottom
  const Decoded r = render_and_decode(s, 0, 1400, 120, 136);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].kind, LightKind::kCutOff);
}

TEST(StripeDecoder, TinyDiscIsTooSmall) {
  const SyntheticScene s = one_disc(300.0, 300.0, 9.0, 2025.8);
  const Decoded r = render_and_decode(s, 280, 280, 40, 40);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].kind, LightKind::kTooSmall);
  EXPECT_EQ(r.detections[0].frequency_hz, 0.0);
}

TEST(StripeDecoder, DiscWithTooFewStripesIsTooSmall) {
  // 1565.4 Hz at 29 us is a 22-row period: a 30 px disc spans 1.4 periods.
  const SyntheticScene s = one_disc(300.0, 300.0, 30.0, 1565.4);
  const Decoded r = render_and_decode(s, 270, 270, 60, 60);
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].kind, LightKind::kTooSmall);
}

// A disc spanning 1.7-2 periods (issue 12: 1665 Hz and 2000 Hz LEDs were
// missed; the decoder asked for two periods) is read within 1 %; a disc
// spanning 1.2 periods is not read at all rather than misread.
TEST(StripeDecoder, DiscsOfFewPeriodsAreReadOrRefusedNeverMisread) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int read = 0;
  for (int trial = 0; trial < 24; ++trial) {
    SyntheticScene s;
    s.line_time_s = 25e-6;
    s.exposure_s = 40e-6;
    s.blur_sigma_px = 0.8;
    s.noise_sigma = 1.0;
    const double f = trial % 2 == 0 ? 1665.0 : 2000.0;  // 24 and 20 rows
    const double period_rows = 1.0 / (f * s.line_time_s);
    const double periods = 1.7 + 0.3 * uni(rng);
    const double d = periods * period_rows + 5.0;  // the profile spans d - 5 rows
    s.discs.push_back(SyntheticDisc{300.0 + uni(rng), 300.0 + uni(rng), d, f, uni(rng) / f, 180.0});
    const int side = static_cast<int>(d) + 30;
    const Decoded r = render_and_decode(s, 300 - side / 2, 300 - side / 2, side, side);
    ASSERT_EQ(r.detections.size(), 1u) << "trial " << trial;
    const Detection& det = r.detections[0];
    EXPECT_EQ(det.kind, LightKind::kModulated) << "trial " << trial << ": " << periods << " periods";
    if (det.kind == LightKind::kModulated) {
      ++read;
      EXPECT_NEAR(det.frequency_hz, f, 0.01 * f) << "trial " << trial;
    }
  }
  EXPECT_EQ(read, 24);
  for (int trial = 0; trial < 16; ++trial) {
    SyntheticScene s;
    s.line_time_s = 20e-6;
    s.exposure_s = 40e-6;
    s.noise_sigma = 1.0;
    const double f = 1500.0;  // 33.3 rows: a 45 px disc spans 1.2 periods
    s.discs.push_back(SyntheticDisc{300.0 + uni(rng), 300.0 + uni(rng), 45.0, f, uni(rng) / f, 180.0});
    const Decoded r = render_and_decode(s, 260, 260, 80, 80);
    for (const Detection& det : r.detections) {
      if (det.kind == LightKind::kModulated) {
        EXPECT_NEAR(det.frequency_hz, f, 0.03 * f) << "trial " << trial;
      }
    }
  }
}

TEST(StripeDecoder, TwoLightsInOneCropAreBothDecoded) {
  SyntheticScene s = one_disc(500.0, 500.0, 100.0, 1565.4);
  s.discs.push_back(SyntheticDisc{640.0, 505.0, 110.0, 4919.8, 0.1e-4, 200.0});
  const Decoded r = render_and_decode(s, 430, 430, 290, 150);
  ASSERT_EQ(r.detections.size(), 2u);
  for (const Detection& d : r.detections) {
    ASSERT_EQ(d.kind, LightKind::kModulated);
    const SyntheticDisc& truth = d.u_px < 570.0 ? s.discs[0] : s.discs[1];
    EXPECT_NEAR(d.frequency_hz, truth.frequency_hz, 5.0);
    EXPECT_NEAR(d.u_px, truth.cx_px, 0.1);
    EXPECT_NEAR(d.v_px, truth.cy_px, 0.1);
    EXPECT_NEAR(d.diameter_px, truth.diameter_px, 0.2);
  }
}

TEST(StripeDecoder, PeriodsAlignedWithTheLineTimeHaveExactPartialRows) {
  // Table 1's periods are integer multiples of the line time; with the
  // edges half a row off, two rows per period are half exposed (Fig. 5,
  // bottom). The period must still come out to the row.
  for (int period_rows : {7, 12, 17, 22}) {
    SyntheticScene s = one_disc(800.0, 600.0, 130.0, 1.0 / (period_rows * 29e-6));
    s.discs[0].phase_s = 0.5 * 29e-6;
    s.exposure_s = 29e-6;
    const Decoded r = render_and_decode(s, 720, 520, 160, 160);
    ASSERT_EQ(r.detections.size(), 1u);
    ASSERT_EQ(r.detections[0].kind, LightKind::kModulated);
    EXPECT_NEAR(r.detections[0].period_rows, period_rows, 2e-3 * period_rows);
  }
}

TEST(StripeDecoder, SaturatedDiscKeepsItsDiameterWithinItsSigma) {
  SyntheticScene s = one_disc(800.2, 600.6, 130.0, 2025.8);
  s.discs[0].amplitude = 320.0;  // clipped at 255
  const Decoded r = render_and_decode(s, 720, 520, 160, 160);
  ASSERT_EQ(r.detections.size(), 1u);
  const Detection& d = r.detections[0];
  ASSERT_EQ(d.kind, LightKind::kModulated);
  EXPECT_NEAR(d.frequency_hz, 2025.8, 5.0);
  EXPECT_NEAR(d.u_px, 800.2, 0.1);
  EXPECT_NEAR(d.v_px, 600.6, 0.2);
  EXPECT_LT(std::abs(d.diameter_px - 130.0), 2.0 * d.diameter_sigma_px + 0.05);
}

TEST(StripeDecoder, EmptyOrFlatCropsHaveNoLight) {
  SyntheticScene s;
  s.noise_sigma = 2.0;
  EXPECT_TRUE(render_and_decode(s, 100, 100, 160, 160).detections.empty());
  const GrayImage white(160, 160, 255);
  const SyntheticScene cam;
  const Expected<std::vector<Detection>> r =
      decode_crop(white.view(), Roi{0, 0, 160, 160}, camera_for(cam));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->empty());
}

TEST(StripeDecoder, RejectsBadInputsNamingTheValue) {
  const SyntheticScene s;
  const CameraModel camera = camera_for(s);
  const GrayImage img(64, 64, 10);
  auto code = [&](const GrayImageView& v, const Roi& roi, const CameraModel& c) {
    const Expected<std::vector<Detection>> r = decode_crop(v, roi, c);
    return r.ok() ? std::string("ok") : r.error().message;
  };
  EXPECT_NE(code(GrayImageView{}, Roi{0, 0, 0, 0}, camera).find("empty"), std::string::npos);
  GrayImageView bad_stride = img.view();
  bad_stride.stride_bytes = 10;
  EXPECT_NE(code(bad_stride, Roi{0, 0, 64, 64}, camera).find("stride 10"), std::string::npos);
  EXPECT_NE(code(img.view(), Roi{0, 0, 64, 63}, camera).find("differs"), std::string::npos);
  EXPECT_NE(code(img.view(), Roi{2000, 0, 64, 64}, camera).find("outside"), std::string::npos);
  CameraModel no_line_time = camera;
  no_line_time.line_time_s = std::nan("");
  EXPECT_NE(code(img.view(), Roi{0, 0, 64, 64}, no_line_time).find("line_time_s"), std::string::npos);
  GrayImageView huge{img.pixels.data(), kMaxCropWidthPx + 1, 1, kMaxCropWidthPx + 1};
  const Expected<std::vector<Detection>> r = decode_crop(huge, Roi{0, 0, kMaxCropWidthPx + 1, 1}, camera);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kLimitExceeded);
}

TEST(StripeDecoder, AnyPixelsDecodeWithoutCrashing) {
  const SyntheticScene s;
  const CameraModel camera = camera_for(s);
  std::uint32_t x = 99;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + trial % 97, h = 1 + (trial * 7) % 131;
    GrayImage img(w, h);
    const int mode = trial % 4;
    for (int i = 0; i < w * h; ++i) {
      x = x * 1664525u + 1013904223u;
      const std::uint8_t v = static_cast<std::uint8_t>(x >> 24);
      img.pixels[static_cast<std::size_t>(i)] =
          mode == 0 ? v : mode == 1 ? static_cast<std::uint8_t>((i / w) % 2 ? 255 : 0)
                    : mode == 2 ? static_cast<std::uint8_t>(((i % w) + (i / w)) % 2 ? 255 : 0)
                                : static_cast<std::uint8_t>(v > 200 ? 255 : 0);
    }
    const Expected<std::vector<Detection>> r = decode_crop(img.view(), Roi{0, 0, w, h}, camera);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_LE(r->size(), static_cast<std::size_t>(kMaxLightsPerCrop));
    expect_within_crop(*r, Roi{0, 0, w, h});
    for (const Detection& d : *r) {
      EXPECT_TRUE(std::isfinite(d.u_px) && std::isfinite(d.v_px) && std::isfinite(d.diameter_px));
      EXPECT_GE(d.confidence, 0.0);
      EXPECT_LE(d.confidence, 1.0);
    }
  }
}

}  // namespace
}  // namespace vlp
