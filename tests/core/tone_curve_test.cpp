// The tone curve against analytic truth: an LED's exact partial-row
// exposure encoded through a known gamma, and a blurred disc whose true
// edge is known.

#include "core/tone_curve.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/stripe_decoder.h"
#include "tests/core/synthetic_disc.h"

namespace vlp {
namespace {

double encode(double linear, double gamma) { return 255.0 * std::pow(std::clamp(linear, 0.0, 255.0) / 255.0, 1.0 / gamma); }

// Rows of a 50 %-duty LED over `background` (light), exposed `exposure_s`
// at 20 us a row, through `gamma`, with noise of `noise` in values.
RowProfile encoded_stripes(double period_rows, double exposure_s, double gamma, double background, double amplitude,
                           int rows, double phase, double noise, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise);
  RowProfile p;
  const double line_s = 20e-6, f = 1.0 / (period_rows * line_s);
  for (int i = 0; i < rows; ++i) {
    const double light = background + amplitude * testing::on_fraction((i + phase) * line_s, exposure_s, f);
    p.value.push_back(encode(light, gamma) + (noise > 0.0 ? n(rng) : 0.0));
    p.weight.push_back(60.0);
  }
  return p;
}

TEST(ToneCurve, TableIsThePowerLaw) {
  const ToneCurve linear;
  EXPECT_TRUE(linear.linear());
  EXPECT_DOUBLE_EQ(linear.at(std::uint8_t{37}), 37.0);
  const ToneCurve srgb(2.2);
  EXPECT_FALSE(srgb.linear());
  EXPECT_NEAR(srgb.at(std::uint8_t{128}), 255.0 * std::pow(128.0 / 255.0, 2.2), 1e-9);
  EXPECT_NEAR(srgb.at(127.5), 0.5 * (srgb.at(std::uint8_t{127}) + srgb.at(std::uint8_t{128})), 1e-9);
  EXPECT_DOUBLE_EQ(srgb.at(300.0), 255.0);
  EXPECT_DOUBLE_EQ(srgb.at(-3.0), 0.0);
}

// Gamma recovered from stripes alone, for deep and shallow stripes (a
// 4x exposure over a 13-row period swings only from 35 % to 65 %), over
// phases and with noise; a linear output stays exactly linear.
TEST(ToneCurve, GammaFromTheStripesAntisymmetry) {
  std::mt19937 rng(1);
  struct Case {
    double period_rows, exposure_s, tolerance;
  };
  for (const Case c : {Case{27.0, 50e-6, 0.03}, Case{19.0, 200e-6, 0.05}, Case{13.0, 200e-6, 0.25}}) {
    for (const double gamma : {1.0, 1.8, 2.2, 2.6}) {
      for (int k = 0; k < 6; ++k) {
        const RowProfile p = encoded_stripes(c.period_rows, c.exposure_s, gamma, 8.1, 185.0, 120, k * 0.37, 0.3, rng);
        const Expected<ToneEstimate> e = estimate_tone_gamma(p, c.period_rows);
        ASSERT_TRUE(e.ok()) << e.error().message;
        if (gamma == 1.0) {
          EXPECT_NEAR(e->gamma, 1.0, 0.1) << c.period_rows << " rows, phase " << k;
        } else {
          EXPECT_NEAR(e->gamma, gamma, c.tolerance * gamma) << c.period_rows << " rows, phase " << k;
        }
        EXPECT_LE(e->misfit, e->linear_misfit);
      }
    }
  }
}

TEST(ToneCurve, SaturatedOrFlatProfilesShowNoCurve) {
  std::mt19937 rng(2);
  // Everything clipped: no unclipped pair.
  RowProfile clipped = encoded_stripes(27.0, 50e-6, 2.2, 8.1, 900.0, 120, 0.0, 0.0, rng);
  for (double& v : clipped.value) v = std::max(v, 250.0);
  EXPECT_FALSE(estimate_tone_gamma(clipped, 27.0).ok());
  RowProfile flat;
  flat.value.assign(80, 120.0);
  flat.weight.assign(80, 1.0);
  EXPECT_FALSE(estimate_tone_gamma(flat, 20.0).ok());
  EXPECT_EQ(estimate_tone_gamma(flat, 0.0).error().code, ErrorCode::kInvalidArgument);
}

// A gamma-2.2 disc under a 1.8 px PSF: its half-plateau crossings lie
// outside the edge and the disc reads ~2 % large; measured in light its
// diameter is the true one.
TEST(ToneCurve, DecoderMeasuresTheTrueDiameterThroughAGamma) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double biased = 0.0, corrected = 0.0;
  const int trials = 8;
  for (int k = 0; k < trials; ++k) {
    testing::SyntheticScene s;
    s.line_time_s = 20e-6;
    s.exposure_s = 200e-6;
    s.background = 8.1;
    s.blur_sigma_px = 1.8;
    s.edge_sigma_px = 0.3;
    const double d = 126.0 + 8.0 * uni(rng);
    s.discs.push_back(testing::SyntheticDisc{500.0 + uni(rng), 400.0 + uni(rng), d, 1851.85, uni(rng) * 540e-6, 185.0});
    GrayImage img = testing::render(s, 420, 320, 160, 160);
    std::normal_distribution<double> noise(0.0, 1.5);
    for (auto& v : img.pixels) {
      // The renderer's 8-bit linear values, taken back to light, noised, encoded.
      v = static_cast<std::uint8_t>(std::lround(encode(v + noise(rng), 2.2)));
    }
    CameraModel cam;
    cam.width_px = 2048;
    cam.height_px = 1536;
    cam.fx_px = cam.fy_px = 2196.0;
    cam.cx_px = 1023.5;
    cam.cy_px = 767.5;
    cam.line_time_s = s.line_time_s;
    cam.exposure_s = s.exposure_s;
    StripeDecoderConfig off;
    off.correct_tone = false;
    const auto plain = decode_crop(img.view(), Roi{420, 320, 160, 160}, cam, off);
    const auto toned = decode_crop(img.view(), Roi{420, 320, 160, 160}, cam);
    ASSERT_TRUE(plain.ok() && toned.ok());
    ASSERT_EQ(plain->size(), 1u);
    ASSERT_EQ(toned->size(), 1u);
    ASSERT_EQ(toned->front().kind, LightKind::kModulated);
    biased += plain->front().diameter_px - d;
    corrected += toned->front().diameter_px - d;
    EXPECT_NEAR(toned->front().u_px, s.discs[0].cx_px, 0.1);
    EXPECT_NEAR(toned->front().v_px, s.discs[0].cy_px, 0.2);
  }
  EXPECT_GT(biased / trials, 1.5);
  EXPECT_NEAR(corrected / trials, 0.0, 0.25);
}

}  // namespace
}  // namespace vlp
