// The extractor on full 2048x1536 synthetic frames: finding striped discs
// among interference, tracking them as they move, losing and re-finding
// them, and handing crops the decoder can read.

#include "core/roi_extractor.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "core/stripe_decoder.h"
#include "tests/core/synthetic_disc.h"

namespace vlp {
namespace {

using testing::SyntheticDisc;
using testing::SyntheticScene;
using testing::SyntheticStrip;

SyntheticScene ceiling_scene() {
  SyntheticScene s;
  s.noise_sigma = 2.0;
  s.background = 18.0;
  s.discs = {
      {400.0, 300.0, 120.0, 1565.4, 1.1e-4, 200.0},
      {1200.0, 800.0, 140.0, 2025.8, 0.7e-4, 180.0},
      {1700.0, 400.0, 100.0, 2869.9, 0.2e-4, 220.0},
      {900.0, 1300.0, 110.0, 4919.8, 0.5e-4, 160.0},
  };
  s.strips = {{200.0, 1000.0, 700.0, 1030.0, 150.0}};  // a strip light
  return s;
}

GrayImage render_frame(const SyntheticScene& s) {
  return testing::render(s, 0, 0, s.sensor_width_px, s.sensor_height_px);
}

bool contains(const Roi& roi, const SyntheticDisc& d) {
  const double r = 0.5 * d.diameter_px;
  return roi.x_px <= d.cx_px - r && roi.y_px <= d.cy_px - r &&
         roi.x_px + roi.width_px - 1 >= d.cx_px + r && roi.y_px + roi.height_px - 1 >= d.cy_px + r;
}

// Every disc lies inside exactly one ROI, and no ROI holds no disc.
void expect_rois_cover(const std::vector<Roi>& rois, const std::vector<SyntheticDisc>& discs) {
  for (const SyntheticDisc& d : discs) {
    int n = 0;
    for (const Roi& roi : rois) n += contains(roi, d) ? 1 : 0;
    EXPECT_EQ(n, 1) << "disc at " << d.cx_px << ", " << d.cy_px;
  }
  EXPECT_EQ(rois.size(), discs.size());
}

TEST(RoiExtractor, SearchFindsEveryDiscAndSkipsTheStripLight) {
  const SyntheticScene s = ceiling_scene();
  const GrayImage frame = render_frame(s);
  RoiExtractor extractor;
  EXPECT_FALSE(extractor.tracking());
  const std::vector<Roi> rois = extractor.extract(frame.view());
  expect_rois_cover(rois, s.discs);
  EXPECT_TRUE(extractor.tracking());
  for (const Roi& roi : rois) {
    // Crops stay small: the disc plus its margin, not half the frame.
    EXPECT_LT(roi.width_px, 200);
    EXPECT_LT(roi.height_px, 200);
  }
}

// Bounding box of the pixels at or above `level`.
Roi lit_box(const GrayImageView& frame, std::uint8_t level) {
  int x0 = frame.width_px, y0 = frame.height_px, x1 = -1, y1 = -1;
  for (int y = 0; y < frame.height_px; ++y) {
    for (int x = 0; x < frame.width_px; ++x) {
      if (frame.at(x, y) < level) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  return Roi{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

bool inside(const Roi& inner, const Roi& outer) {
  return outer.x_px <= inner.x_px && outer.y_px <= inner.y_px &&
         outer.x_px + outer.width_px >= inner.x_px + inner.width_px &&
         outer.y_px + outer.height_px >= inner.y_px + inner.height_px;
}

// The labelling runs on 4x block maxima; the box is then taken back to the
// pixels, so a crop is the light plus the margin asked for wherever the
// disc sits on the block grid (every pixel more is sent and inflated).
TEST(RoiExtractor, BoxesFollowTheLitPixelsNotTheDecimationBlocks) {
  RoiExtractorConfig config;
  config.margin_px = 0;
  config.margin_fraction = 0.0;
  for (int dy = 0; dy < 4; ++dy) {
    for (int dx = 0; dx < 4; ++dx) {
      SyntheticScene s;
      s.background = 20.0;
      // Unmodulated, so every row of the disc is lit and no growth applies;
      // the extractor's threshold lies between 60 and 100 here.
      s.discs = {{600.0 + dx + 0.3, 500.0 + dy + 0.6, 90.0, 0.0, 0.0, 180.0}};
      const GrayImage frame = render_frame(s);
      RoiExtractor extractor(config);
      const std::vector<Roi> rois = extractor.extract(frame.view());
      ASSERT_EQ(rois.size(), 1u);
      const Roi& roi = rois.front();
      EXPECT_TRUE(inside(lit_box(frame.view(), 100), roi)) << "offset " << dx << ", " << dy << ": cuts the disc";
      EXPECT_TRUE(inside(roi, lit_box(frame.view(), 60)))
          << "offset " << dx << ", " << dy << ": " << roi.x_px << "," << roi.y_px << " " << roi.width_px << "x"
          << roi.height_px << " reaches past the disc";
    }
  }
}

TEST(RoiExtractor, CropsDecodeToTheDiscsFrequencies) {
  const SyntheticScene s = ceiling_scene();
  const GrayImage frame = render_frame(s);
  RoiExtractor extractor;
  CameraModel camera;
  camera.width_px = s.sensor_width_px;
  camera.height_px = s.sensor_height_px;
  camera.line_time_s = s.line_time_s;
  camera.exposure_s = s.exposure_s;
  for (const Roi& roi : extractor.extract(frame.view())) {
    const GrayImageView crop = frame.view().crop(roi.x_px, roi.y_px, roi.width_px, roi.height_px);
    const Expected<std::vector<Detection>> dets = decode_crop(crop, roi, camera);
    ASSERT_TRUE(dets.ok()) << dets.error().message;
    ASSERT_EQ(dets->size(), 1u);
    const Detection& det = dets->front();
    ASSERT_EQ(det.kind, LightKind::kModulated);
    bool matched = false;
    for (const SyntheticDisc& d : s.discs) {
      if (std::hypot(det.u_px - d.cx_px, det.v_px - d.cy_px) < 0.2) {
        matched = true;
        EXPECT_NEAR(det.frequency_hz, d.frequency_hz, 5.0);
        EXPECT_NEAR(det.diameter_px, d.diameter_px, 0.2);
      }
    }
    EXPECT_TRUE(matched) << det.u_px << ", " << det.v_px;
  }
}

// A dark stripe across the top or bottom of a disc shortens its bright box
// by up to half a period (17 rows at 1.5 kHz and 20 us); the crop must still
// hold the whole disc with room for the decoder, whatever the stripes' phase.
TEST(RoiExtractor, CropsHoldTheWholeDiscWhateverTheStripePhase) {
  SyntheticScene s;
  s.line_time_s = 20e-6;
  s.exposure_s = 20e-6;
  s.noise_sigma = 2.0;
  const double frequency_hz = 1500.0, period_s = 1.0 / frequency_hz;
  CameraModel camera;
  camera.width_px = s.sensor_width_px;
  camera.height_px = s.sensor_height_px;
  camera.line_time_s = s.line_time_s;
  camera.exposure_s = s.exposure_s;
  constexpr int kPhases = 16;
  for (int k = 0; k < kPhases; ++k) {
    s.discs = {{1000.0, 700.0, 130.0, frequency_hz, k * period_s / kPhases, 180.0}};
    const GrayImage frame = render_frame(s);
    RoiExtractor extractor;
    const std::vector<Roi> rois = extractor.extract(frame.view());
    ASSERT_EQ(rois.size(), 1u) << "phase " << k;
    const Roi& roi = rois.front();
    // The decoder needs the edge's foot and some background around it.
    constexpr double kClearancePx = 4.0;
    const double r = 0.5 * s.discs[0].diameter_px + kClearancePx;
    EXPECT_LE(roi.y_px, 700.0 - r) << "phase " << k << ": top cut";
    EXPECT_GE(roi.y_px + roi.height_px - 1, 700.0 + r) << "phase " << k << ": bottom cut";
    const GrayImageView crop = frame.view().crop(roi.x_px, roi.y_px, roi.width_px, roi.height_px);
    const Expected<std::vector<Detection>> dets = decode_crop(crop, roi, camera);
    ASSERT_TRUE(dets.ok()) << dets.error().message;
    ASSERT_EQ(dets->size(), 1u);
    EXPECT_EQ(dets->front().kind, LightKind::kModulated) << "phase " << k << ": " << to_string(dets->front().kind);
    EXPECT_NEAR(dets->front().frequency_hz, frequency_hz, 5.0) << "phase " << k;
  }
}

TEST(RoiExtractor, TracksMovingDiscs) {
  SyntheticScene s = ceiling_scene();
  RoiExtractorConfig config;
  config.full_search_interval_frames = 1000;  // tracking only
  RoiExtractor extractor(config);
  ASSERT_EQ(extractor.extract(render_frame(s).view()).size(), 4u);
  for (int frame = 1; frame <= 6; ++frame) {
    for (SyntheticDisc& d : s.discs) {
      d.cx_px += 45.0;  // ~1 rad/s of yaw at 30 fps moves the image this far
      d.cy_px -= 20.0;
    }
    s.seed = static_cast<std::uint32_t>(frame + 1);
    const std::vector<Roi> rois = extractor.extract(render_frame(s).view());
    EXPECT_TRUE(extractor.tracking());
    // The right disc leaves the frame at x = 2048 + r: keep to the others.
    std::vector<SyntheticDisc> inside;
    for (const SyntheticDisc& d : s.discs) {
      if (d.cx_px + 0.5 * d.diameter_px < s.sensor_width_px - 1) inside.push_back(d);
    }
    for (const SyntheticDisc& d : inside) {
      int n = 0;
      for (const Roi& roi : rois) n += contains(roi, d) ? 1 : 0;
      EXPECT_EQ(n, 1) << "frame " << frame << " disc at " << d.cx_px << ", " << d.cy_px;
    }
  }
}

TEST(RoiExtractor, LosesAnLedThatGoesDarkAndFindsANewOne) {
  SyntheticScene s = ceiling_scene();
  RoiExtractorConfig config;
  config.frames_before_lost = 2;
  config.full_search_interval_frames = 5;
  RoiExtractor extractor(config);
  ASSERT_EQ(extractor.extract(render_frame(s).view()).size(), 4u);
  // Outage of one LED: it is not reported, and after frames_before_lost a
  // full search runs and the others are still tracked.
  const SyntheticDisc dark = s.discs.back();
  s.discs.pop_back();
  for (int frame = 0; frame < 3; ++frame) {
    expect_rois_cover(extractor.extract(render_frame(s).view()), s.discs);
  }
  // A light entering the view is picked up by the periodic full search.
  s.discs.push_back(dark);
  s.discs.back().cx_px = 1500.0;
  s.discs.back().cy_px = 1250.0;
  bool seen = false;
  for (int frame = 0; frame < config.full_search_interval_frames && !seen; ++frame) {
    const std::vector<Roi> rois = extractor.extract(render_frame(s).view());
    for (const Roi& roi : rois) seen = seen || contains(roi, s.discs.back());
  }
  EXPECT_TRUE(seen);
}

// Frames in which a disc entering across the right edge at `speed_px`
// per frame is whole on the sensor but lies in no ROI, while the extractor
// only tracks (no periodic full search) a disc already in view.
int whole_but_missed_frames(const RoiExtractorConfig& config, double speed_px) {
  SyntheticScene s;
  s.sensor_width_px = 1024;  // a quarter of the pixels: the test stays quick
  s.sensor_height_px = 768;
  s.noise_sigma = 2.0;
  s.discs = {{300.0, 300.0, 130.0, 1515.2, 0.0, 190.0}};
  RoiExtractor extractor(config);
  EXPECT_EQ(extractor.extract(render_frame(s).view()).size(), 1u);
  const double r = 65.0;
  s.discs.push_back({s.sensor_width_px - 1 + r - 5.0, 500.0, 2.0 * r, 2631.6, 0.0, 190.0});
  int missed = 0;
  for (int frame = 1; frame <= 12; ++frame) {
    s.seed = static_cast<std::uint32_t>(frame + 1);
    const std::vector<Roi> rois = extractor.extract(render_frame(s).view());
    const SyntheticDisc& entering = s.discs.back();
    if (entering.cx_px + r < s.sensor_width_px - 1) {
      bool covered = false;
      for (const Roi& roi : rois) covered = covered || contains(roi, entering);
      missed += covered ? 0 : 1;
    }
    s.discs.back().cx_px -= speed_px;
  }
  return missed;
}

TEST(RoiExtractor, ALightEnteringAtTheEdgeIsFoundWhileTracking) {
  RoiExtractorConfig config;
  config.full_search_interval_frames = 1000;  // tracking only
  // 0.8 m/s under a 2.73 m ceiling moves the image ~23 px per frame; 1 rad/s
  // near the sensor's corner ~45 px.
  EXPECT_EQ(whole_but_missed_frames(config, 23.0), 0);
  EXPECT_EQ(whole_but_missed_frames(config, 45.0), 0);
  // Without the entry band the same light waits for a full search.
  config.entry_band_px = 0;
  EXPECT_GT(whole_but_missed_frames(config, 23.0), 0);
}

// Two stops of a robot that streams no frames while driving between them:
// at the second, another light lies where the first stop's light was (the
// track finds it), and a second light sits in the middle of the view.
// Returns whether the second stop's first frame crops that second light;
// frames are timed when `second_stop_after_ns` is set, the second stop
// coming that long after the first stop's first frame.
bool second_stop_finds_the_middle_light(std::optional<TimeNs> second_stop_after_ns) {
  const bool timed = second_stop_after_ns.has_value();
  SyntheticScene s;
  s.sensor_width_px = 1024;
  s.sensor_height_px = 768;
  s.noise_sigma = 2.0;
  s.discs = {{300.0, 300.0, 130.0, 1515.2, 0.0, 190.0}};
  RoiExtractorConfig config;
  config.full_search_interval_frames = 1000;  // no periodic search in this short run
  RoiExtractor extractor(config);
  const TimeNs first_stop_ns = 1'000'000'000;
  for (int k = 0; k < 3; ++k) {
    s.seed = static_cast<std::uint32_t>(k + 1);
    const GrayImage frame = render_frame(s);
    if (timed) extractor.extract(frame.view(), first_stop_ns + k * 100'000'000);
    else extractor.extract(frame.view());
  }
  s.discs = {{320.0, 310.0, 130.0, 2631.6, 0.0, 190.0}, {600.0, 420.0, 130.0, 5000.0, 0.0, 190.0}};
  const GrayImage frame = render_frame(s);
  const std::vector<Roi> rois = timed ? extractor.extract(frame.view(), first_stop_ns + *second_stop_after_ns)
                                      : extractor.extract(frame.view());
  bool found = false;
  for (const Roi& roi : rois) found = found || contains(roi, s.discs[1]);
  return found;
}

TEST(RoiExtractor, AGapInTimeStartsAFullSearch) {
  EXPECT_TRUE(second_stop_finds_the_middle_light(TimeNs{3'000'000'000}));
  // Time going backwards: another stream, search in full too.
  EXPECT_TRUE(second_stop_finds_the_middle_light(TimeNs{-1'000'000'000}));
  // Within the gap the track holds (so a stream at 30 fps keeps its cheap
  // tracking), and so it does for untimed frames, taken as consecutive: the
  // middle light waits for a periodic search.
  EXPECT_FALSE(second_stop_finds_the_middle_light(TimeNs{300'000'000}));
  EXPECT_FALSE(second_stop_finds_the_middle_light(std::nullopt));
}

TEST(RoiExtractor, TrackingGapMustBePositive) {
  RoiExtractorConfig bad;
  bad.max_tracking_gap_ns = 0;
  EXPECT_NE(validate(bad).error().message.find("max_tracking_gap_ns"), std::string::npos);
}

TEST(RoiExtractor, DiscCutByTheFrameEdgeGivesAClampedRoi) {
  SyntheticScene s;
  s.discs = {{30.0, 700.0, 120.0, 2025.8, 0.0, 200.0}};  // 30 px of 60 px radius cut off
  RoiExtractor extractor;
  const std::vector<Roi> rois = extractor.extract(render_frame(s).view());
  ASSERT_EQ(rois.size(), 1u);
  EXPECT_EQ(rois[0].x_px, 0);
  EXPECT_GE(rois[0].x_px + rois[0].width_px - 1, 30 + 60);
  EXPECT_LE(rois[0].y_px, 700 - 60);
  EXPECT_GE(rois[0].y_px + rois[0].height_px - 1, 700 + 60);
}

TEST(RoiExtractor, DarkOrFlatFrameHasNoRois) {
  RoiExtractor extractor;
  EXPECT_TRUE(extractor.extract(GrayImage(2048, 1536, 0).view()).empty());
  EXPECT_TRUE(extractor.extract(GrayImage(2048, 1536, 255).view()).empty());
  EXPECT_FALSE(extractor.tracking());
}

TEST(RoiExtractor, BadFramesGiveNoRoisAndResetTracking) {
  const SyntheticScene s = ceiling_scene();
  const GrayImage frame = render_frame(s);
  RoiExtractor extractor;
  ASSERT_FALSE(extractor.extract(frame.view()).empty());
  GrayImageView bad = frame.view();
  bad.stride_bytes = bad.width_px - 1;
  EXPECT_FALSE(check_frame(bad).ok());
  EXPECT_TRUE(extractor.extract(bad).empty());
  EXPECT_FALSE(extractor.tracking());
  EXPECT_TRUE(extractor.extract(GrayImageView{}).empty());
  GrayImageView huge{frame.pixels.data(), kMaxFrameWidthPx + 1, 1, kMaxFrameWidthPx + 1};
  EXPECT_EQ(check_frame(huge).error().code, ErrorCode::kLimitExceeded);
}

TEST(RoiExtractor, FramesUpTo64MegapixelsAreAccepted) {
  // check_frame reads no pixel: views of any size over one byte suffice.
  const std::uint8_t pixel = 0;
  EXPECT_TRUE(check_frame(GrayImageView{&pixel, 7712, 4352, 7712}).ok());  // a 33 MP phone sensor
  EXPECT_TRUE(check_frame(GrayImageView{&pixel, 8192, 8192, 8192}).ok());  // 64 Mi pixels exactly
  const Status over = check_frame(GrayImageView{&pixel, 8192, 8193, 8192});
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(over.error().message.find(std::to_string(kMaxFramePixels)), std::string::npos) << over.error().message;
}

TEST(RoiExtractor, InvalidConfigIsNamedAndReplacedByDefaults) {
  RoiExtractorConfig c;
  c.decimation = 0;
  const Status s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("decimation"), std::string::npos);
  c.max_rois = 3;
  const RoiExtractor extractor(c);
  EXPECT_EQ(extractor.config().decimation, RoiExtractorConfig{}.decimation);
  EXPECT_EQ(extractor.config().max_rois, 3);
}

TEST(RoiExtractor, NoiseFrameDoesNotCrashAndStaysBounded) {
  GrayImage noise(1024, 768);
  std::uint32_t x = 12345;
  for (std::uint8_t& p : noise.pixels) {
    x = x * 1664525u + 1013904223u;
    p = static_cast<std::uint8_t>(x >> 24);
  }
  RoiExtractor extractor;
  EXPECT_LE(extractor.extract(noise.view()).size(), static_cast<std::size_t>(kMaxRois));
}

}  // namespace
}  // namespace vlp
