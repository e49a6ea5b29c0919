// Stripe decoder cost on one 160x160 crop holding a 130 px disc with blur
// and noise (issue 2: decoding + solving <= 100 us on one core, so the
// decoder alone must take well under that), plus the identifier.

#include <benchmark/benchmark.h>

#include <cmath>

#include "core/led_identifier.h"
#include "core/stripe_decoder.h"
#include "tests/core/synthetic_disc.h"

namespace {

constexpr int kCropPx = 160;

vlp::CameraModel camera() {
  vlp::CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = 29e-6;
  c.exposure_s = 60e-6;
  return c;
}

vlp::GrayImage crop(double frequency_hz) {
  vlp::testing::SyntheticScene s;
  s.blur_sigma_px = 1.0;
  s.noise_sigma = 2.0;
  s.discs = {{1000.3, 700.6, 130.0, frequency_hz, 0.3e-4, 190.0}};
  return vlp::testing::render(s, 1000 - kCropPx / 2, 700 - kCropPx / 2, kCropPx, kCropPx);
}

void BM_DecodeCrop160(benchmark::State& state) {
  const double frequency_hz = static_cast<double>(state.range(0));
  const vlp::GrayImage image = crop(frequency_hz);
  const vlp::Roi roi{1000 - kCropPx / 2, 700 - kCropPx / 2, kCropPx, kCropPx};
  const vlp::CameraModel cam = camera();
  double f = 0.0;
  for (auto _ : state) {
    auto detections = vlp::decode_crop(image.view(), roi, cam);
    benchmark::DoNotOptimize(detections);
    f = detections.ok() && !detections->empty() ? detections->front().frequency_hz : 0.0;
  }
  state.counters["frequency_hz"] = f;
}
BENCHMARK(BM_DecodeCrop160)->Arg(1565)->Arg(2869)->Arg(4919)->Unit(benchmark::kMicrosecond);

// The same without measuring the tone curve (StripeDecoderConfig::
// correct_tone), and on a gamma-2.2 encoded crop (where the curve is
// searched for and the edges fitted twice): what harsh imaging costs.
void BM_DecodeCrop160Tone(benchmark::State& state) {
  const bool correct_tone = state.range(0) != 0;
  const bool gamma_encoded = state.range(1) != 0;
  vlp::GrayImage image = crop(2869.0);
  if (gamma_encoded) {
    for (auto& v : image.pixels) v = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v / 255.0, 1.0 / 2.2)));
  }
  const vlp::Roi roi{1000 - kCropPx / 2, 700 - kCropPx / 2, kCropPx, kCropPx};
  const vlp::CameraModel cam = camera();
  vlp::StripeDecoderConfig config;
  config.correct_tone = correct_tone;
  double d = 0.0;
  for (auto _ : state) {
    auto detections = vlp::decode_crop(image.view(), roi, cam, config);
    benchmark::DoNotOptimize(detections);
    d = detections.ok() && !detections->empty() ? detections->front().diameter_px : 0.0;
  }
  state.counters["diameter_px"] = d;
}
BENCHMARK(BM_DecodeCrop160Tone)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMicrosecond);

void BM_IdentifyInThousandLedMap(benchmark::State& state) {
  vlp::LedMap map;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    map.leds.push_back(vlp::Led{i + 1, 1500.0 + 50.0 * (i % 70),
                                Eigen::Vector3d(0.5 * (i / 70), 0.1 * i, 2.7), 0.15});
  }
  const vlp::PositionHint hint{Eigen::Vector2d(3.0, 40.0), 8.0};
  for (auto _ : state) benchmark::DoNotOptimize(vlp::identify(2001.0, 1.0, map, {}, hint));
}
BENCHMARK(BM_IdentifyInThousandLedMap)->Unit(benchmark::kMicrosecond);

}  // namespace
