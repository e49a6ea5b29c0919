// A bloomed LED drawn from its model, I = background + s(y) g(r) clipped to
// 8 bits: the rows' levels must come back as s, whatever s and however
// narrow the halo; and the reason they are needed: the row sums over a
// smoothed envelope read the period of a pure sinusoid wrong.

#include "core/halo_rows.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace vlp {
namespace {

constexpr double kBackgroundDn = 2.0;
constexpr int kSide = 200;
constexpr double kCentreX = 100.3, kCentreY = 99.6;

// The photos' bare LED (sim/led_models.h): 600 DN at a 5 px emitter's
// outline, falling with a 10 px length, saturated inside ~14 px.
double halo_dn(double x, double y, double length_px) {
  const double r = std::max(std::hypot(x - kCentreX, y - kCentreY) - 5.0, 0.0);
  return 600.0 * std::exp(-r / length_px);
}

GrayImage draw(const std::vector<double>& s, double length_px) {
  GrayImage img(kSide, kSide);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x)
      img.at(x, y) = static_cast<std::uint8_t>(
          std::clamp(std::lround(kBackgroundDn + s[static_cast<std::size_t>(y)] * halo_dn(x, y, length_px)), 0L, 255L));
  return img;
}

const Blob kWholeImage{0, 0, kSide - 1, kSide - 1, 0};

TEST(HaloRows, EachRowsLevelComesBackWhateverItIs) {
  // Levels drawn at random, row by row: nothing periodic to lean on.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> level(0.0, 1.0);
  std::vector<double> s(kSide);
  for (double& v : s) v = level(rng);
  for (double length_px : {6.0, 10.0, 16.0}) {
    SCOPED_TRACE(length_px);
    const GrayImage img = draw(s, length_px);
    const RowProfile got = halo_row_levels(img.view(), kWholeImage, kBackgroundDn, kCentreX, kCentreY);
    ASSERT_EQ(got.value.size(), s.size());
    EXPECT_EQ(got.row_offset, 0.0);
    // Levels share one arbitrary scale: fit it over the weighted rows.
    double sv = 0.0, ss = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      sv += got.weight[i] * got.value[i] * s[i];
      ss += got.weight[i] * s[i] * s[i];
    }
    ASSERT_GT(ss, 0.0);
    const double scale = sv / ss;
    int compared = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      // Rows within two lengths of the centre, where the halo at full level
      // passes 80 DN: their pixels' 8-bit rounding costs under 1 % of it.
      // (Further out a row of level 0.02 is 0 DN everywhere.)
      if (std::abs(static_cast<double>(i) - kCentreY) > 2.0 * length_px) continue;
      ASSERT_GT(got.weight[i], 0.0) << "row " << i;
      ++compared;
      EXPECT_NEAR(got.value[i] / scale, s[i], 0.01) << "row " << i;
    }
    EXPECT_GE(compared, 4.0 * length_px);
  }
}

// A one-period box, zero outside, as the halo path used to smooth the row
// sums into their envelope.
std::vector<double> box(const std::vector<double>& f, double length) {
  const double half = 0.5 * length;
  const int reach = static_cast<int>(std::ceil(half));
  std::vector<double> out(f.size(), 0.0);
  for (int i = 0; i < static_cast<int>(f.size()); ++i) {
    for (int k = -reach; k <= reach; ++k) {
      const int j = i + k;
      if (j < 0 || j >= static_cast<int>(f.size())) continue;
      out[static_cast<std::size_t>(i)] += std::clamp(half - (std::abs(k) - 0.5), 0.0, 1.0) * f[static_cast<std::size_t>(j)];
    }
    out[static_cast<std::size_t>(i)] /= length;
  }
  return out;
}

TEST(HaloRows, LevelsReadTheStripesPeriodWhereTheFlattenedRowSumsCannot) {
  // Sinusoidal stripes, so that the period fit's model is exact and what is
  // left is the profile's own error. The phone's periods at 2000 and
  // 2500 Hz (23.8 and 19.0 rows) over a 10 px halo: the row sums fall by
  // half within ~9 rows, less than a period.
  double worst_flattened = 0.0;
  for (double period_rows : {23.77, 19.02}) {
    for (double phase : {0.0, 0.25, 0.5, 0.75}) {
      SCOPED_TRACE(testing::Message() << period_rows << " rows, phase " << phase);
      std::vector<double> s(kSide);
      for (int y = 0; y < kSide; ++y)
        s[static_cast<std::size_t>(y)] = 0.5 + 0.5 * std::cos(2.0 * std::numbers::pi * (y / period_rows + phase));
      const GrayImage img = draw(s, 10.0);

      const RowProfile levels = halo_row_levels(img.view(), kWholeImage, kBackgroundDn, kCentreX, kCentreY);
      const auto from_levels = estimate_period(levels);
      ASSERT_TRUE(from_levels) << from_levels.error().message;
      EXPECT_NEAR(from_levels->period_rows / period_rows, 1.0, 0.001);

      // The former way: row sums p over E = two one-period boxes of p,
      // weighted E^2 (bloom_stripes.cpp keeps it as a fallback).
      std::vector<double> p(kSide, 0.0);
      for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) p[static_cast<std::size_t>(y)] += img.view().at(x, y) - kBackgroundDn;
      const std::vector<double> e = box(box(p, period_rows), period_rows);
      const double e_max = *std::max_element(e.begin(), e.end());
      RowProfile flat;
      flat.value.assign(p.size(), 0.0);
      flat.weight.assign(p.size(), 0.0);
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (e[i] < 0.05 * e_max) continue;
        flat.value[i] = p[i] / e[i];
        flat.weight[i] = (e[i] / e_max) * (e[i] / e_max);
      }
      const auto from_flat = estimate_period(flat);
      ASSERT_TRUE(from_flat) << from_flat.error().message;
      worst_flattened = std::max(worst_flattened, std::abs(from_flat->period_rows / period_rows - 1.0));
    }
  }
  // The envelope keeps part of the stripes (what one box takes out of
  // E(y) cos(wy) leaves terms in E' and E'', large over a narrow halo),
  // and p / E drifts in phase across the halo: percent-level errors.
  EXPECT_GT(worst_flattened, 0.01);
}

TEST(HaloRows, NoLightOrNoRegionGivesNothing) {
  const GrayImage dark(kSide, kSide, static_cast<std::uint8_t>(kBackgroundDn));
  EXPECT_TRUE(halo_row_levels(dark.view(), kWholeImage, kBackgroundDn, kCentreX, kCentreY).value.empty());
  const GrayImage img = draw(std::vector<double>(kSide, 1.0), 10.0);
  const Blob outside{150, 150, 250, 250, 0};
  EXPECT_TRUE(halo_row_levels(img.view(), outside, kBackgroundDn, kCentreX, kCentreY).value.empty());
  EXPECT_TRUE(halo_row_levels(img.view(), kWholeImage, kBackgroundDn, std::nan(""), kCentreY).value.empty());
  EXPECT_TRUE(halo_row_levels(img.view(), kWholeImage, kBackgroundDn, 1e6, kCentreY).value.empty());
  // Over the region limit: refused before anything is allocated for it.
  const GrayImage wide(1100, 1000, 100);
  EXPECT_TRUE(halo_row_levels(wide.view(), Blob{0, 0, 1099, 999, 0}, kBackgroundDn, 550.0, 500.0).value.empty());
}

}  // namespace
}  // namespace vlp
