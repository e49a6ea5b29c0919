// A bare LED as the photos show it (sim/led_models.h, drawn here by hand so
// that the core's tests need no simulator): a saturated core in a wide
// exponential halo, striped across the whole halo, JPEG-like noise. The
// uniform-disc path cannot read it; the halo path must, with its centre on
// the LED's and no depth claimed from its size.

#include "core/bloom_stripes.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/roi_extractor.h"
#include "core/stripe_decoder.h"

namespace vlp {
namespace {

constexpr double kLineTimeS = 1.0 / 47540.0;  // the Lumia 1020's
constexpr double kExposureS = 1e-4;

CameraModel phone_camera(int width, int height) {
  CameraModel c;
  c.width_px = width;
  c.height_px = height;
  c.fx_px = c.fy_px = 5620.0;
  c.cx_px = 0.5 * (width - 1);
  c.cy_px = 0.5 * (height - 1);
  c.line_time_s = kLineTimeS;
  c.exposure_s = kExposureS;
  return c;
}

// Fraction of [a, b] (in periods) during which a square wave that is on in
// the first half of each period is on.
double on_fraction(double a, double b) {
  auto on_time = [](double t) { return 0.5 * std::floor(t) + std::min(t - std::floor(t), 0.5); };
  return (on_time(b) - on_time(a)) / (b - a);
}

// Level peak_dn * exp(-r / length_px) around (cx, cy) (r from a small
// emitter's outline), each row scaled by the LED's on-fraction over its
// exposure window (the phone camera's 1e-4 s, 4.75 rows; the square wave
// starts `phase` periods into row 0), plus Gaussian noise; clipped to 0..255.
GrayImage bloomed_led(int w, int h, double cx, double cy, double frequency_hz, double peak_dn, double length_px,
                      double noise_dn, unsigned seed, double phase = 0.0) {
  GrayImage img(w, h);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_dn);
  const double period_rows = 1.0 / (frequency_hz * kLineTimeS);
  const double exposure_periods = kExposureS * frequency_hz;
  constexpr double kEmitterRadiusPx = 5.0;
  for (int y = 0; y < h; ++y) {
    const double start = y / period_rows + phase;
    const double on = on_fraction(start, start + exposure_periods);
    for (int x = 0; x < w; ++x) {
      const double r = std::max(std::hypot(x - cx, y - cy) - kEmitterRadiusPx, 0.0);
      const double v = 1.0 + on * peak_dn * std::exp(-r / length_px) + noise(rng);
      img.at(x, y) = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  return img;
}

TEST(BloomStripes, SaturatedCoreInAHaloIsDecodedAcrossTheHalo) {
  // 600 DN at the outline (2.4x full scale), 10 px fall-off: a ~28 px
  // saturated core and a ~97 px halo at 8 DN, as on the phone's photos.
  const CameraModel camera = phone_camera(7712, 4352);
  const Roi roi{3000, 2000, 200, 200};
  for (double f : {2000.0, 2500.0, 3000.0, 3500.0, 4000.0}) {
    for (double phase : {0.0, 0.25, 0.5, 0.75}) {
      SCOPED_TRACE(testing::Message() << f << " Hz, phase " << phase);
      const double cx = 100.3, cy = 99.6;
      const GrayImage img =
          bloomed_led(200, 200, cx, cy, f, 600.0, 10.0, 1.5, static_cast<unsigned>(f + 100.0 * phase), phase);
      auto found = decode_crop(img.view(), roi, camera);
      ASSERT_TRUE(found) << found.error().message;
      const auto modulated = std::find_if(found->begin(), found->end(),
                                          [](const Detection& d) { return d.kind == LightKind::kModulated; });
      ASSERT_NE(modulated, found->end());
      // Each row's level read against the halo's radial profile (core/
      // halo_rows.h): -0.05..+0.12 % over these 20 halos. The row sums over
      // their smoothed envelope, read before, gave -0.8..+1.9 % on them.
      EXPECT_NEAR(modulated->frequency_hz, f, 0.002 * f);
      // The halo is symmetric about the LED, so its centre is the LED's.
      EXPECT_NEAR(modulated->u_px, roi.x_px + cx, 1.0);
      EXPECT_NEAR(modulated->v_px, roi.y_px + cy, 1.5);
      // The halo's size is the optics', not the LED's: no depth from it.
      EXPECT_GE(modulated->diameter_sigma_px, modulated->diameter_px);
    }
  }
}

TEST(BloomStripes, NoHaloOrACutHaloIsLeftToTheDiscPath) {
  // A core the crop cuts on every level gives no answer (nullopt): the
  // decoder keeps what the disc path said.
  const GrayImage img = bloomed_led(200, 200, 100.0, 100.0, 3000.0, 600.0, 10.0, 1.5, 7);
  const GrayImageView cut = img.view().crop(80, 80, 40, 40);
  const Blob core{10, 10, 30, 30, 400};
  EXPECT_FALSE(decode_bloom(cut, core, 1.0, Roi{0, 0, 40, 40}, phone_camera(7712, 4352), StripeDecoderConfig{}));
  // A flat, unmodulated glow is never called modulated.
  GrayImage flat(200, 200, 1);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x)
      flat.at(x, y) = static_cast<std::uint8_t>(
          std::clamp(1.0 + 600.0 * std::exp(-std::max(std::hypot(x - 100.0, y - 100.0) - 5.0, 0.0) / 10.0), 0.0, 255.0));
  auto found = decode_crop(flat.view(), Roi{0, 0, 200, 200}, phone_camera(7712, 4352));
  ASSERT_TRUE(found);
  for (const Detection& d : *found) EXPECT_NE(d.kind, LightKind::kModulated);
}

TEST(BloomStripes, TheHalosReadingWinsOverAClippedCoresOwn) {
  // A disc reading of the clipped core (what the disc path can make of two
  // or three clipped periods: here a harmonic) gives way to the halo's; a
  // disc as wide as the halo, or a core that is not clipped, keeps its own.
  const CameraModel camera = phone_camera(7712, 4352);
  const Roi roi{3000, 2000, 200, 200};
  const GrayImage img = bloomed_led(200, 200, 100.3, 99.6, 2500.0, 600.0, 10.0, 1.5, 5);
  const Blob core{86, 86, 114, 113, 600};
  Detection disc;
  disc.kind = LightKind::kModulated;
  disc.frequency_hz = 7500.0;
  disc.diameter_px = 28.0;
  const auto halo = halo_reading(img.view(), core, 1.0, roi, camera, StripeDecoderConfig{}, disc);
  ASSERT_TRUE(halo);
  EXPECT_NEAR(halo->frequency_hz, 2500.0, 0.002 * 2500.0);
  disc.diameter_px = 0.6 * halo->diameter_px;
  EXPECT_FALSE(halo_reading(img.view(), core, 1.0, roi, camera, StripeDecoderConfig{}, disc));
  disc.diameter_px = 28.0;
  const GrayImage dim = bloomed_led(200, 200, 100.3, 99.6, 2500.0, 200.0, 10.0, 1.5, 5);
  EXPECT_FALSE(halo_reading(dim.view(), core, 1.0, roi, camera, StripeDecoderConfig{}, disc));
}

TEST(BloomStripes, RoiExtractorCropHoldsTheHalo) {
  // The extractor's bright box is the core; the crop must hold the halo
  // the decoder reads, and the decoder must then read it.
  GrayImage frame(800, 600, 1);
  const GrayImage led = bloomed_led(200, 200, 100.0, 100.0, 2500.0, 600.0, 10.0, 1.5, 11);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) frame.at(300 + x, 200 + y) = led.view().at(x, y);
  RoiExtractor extractor;
  const std::vector<Roi> rois = extractor.extract(frame.view());
  ASSERT_EQ(rois.size(), 1u);
  EXPECT_GE(rois[0].width_px, 90);
  const CameraModel camera = phone_camera(800, 600);
  const Roi& r = rois[0];
  auto found = decode_crop(frame.view().crop(r.x_px, r.y_px, r.width_px, r.height_px), r, camera);
  ASSERT_TRUE(found);
  const bool read = std::any_of(found->begin(), found->end(), [](const Detection& d) {
    return d.kind == LightKind::kModulated && std::abs(d.frequency_hz - 2500.0) < 25.0;
  });
  EXPECT_TRUE(read);
}

}  // namespace
}  // namespace vlp
