// ROI extraction cost on a 2048x1536 frame with four striped discs, a strip
// light and noise. Targets (issue 2, one core): search <= 5 ms, tracking
// <= 1 ms per frame.

#include <benchmark/benchmark.h>

#include "core/roi_extractor.h"
#include "tests/core/synthetic_disc.h"

namespace {

using vlp::testing::SyntheticDisc;

const vlp::GrayImage& frame() {
  static const vlp::GrayImage image = [] {
    vlp::testing::SyntheticScene s;
    s.noise_sigma = 2.0;
    s.discs = {{400.0, 300.0, 120.0, 1565.4, 1.1e-4, 200.0},
               {1200.0, 800.0, 140.0, 2025.8, 0.7e-4, 180.0},
               {1700.0, 400.0, 100.0, 2869.9, 0.2e-4, 220.0},
               {900.0, 1300.0, 110.0, 4919.8, 0.5e-4, 160.0}};
    s.strips = {{200.0, 1000.0, 700.0, 1030.0, 150.0}};
    return vlp::testing::render(s, 0, 0, s.sensor_width_px, s.sensor_height_px);
  }();
  return image;
}

void BM_SearchMode(benchmark::State& state) {
  const vlp::GrayImageView view = frame().view();
  vlp::RoiExtractor extractor;
  for (auto _ : state) {
    extractor.reset();  // every frame a full search
    benchmark::DoNotOptimize(extractor.extract(view));
  }
}
BENCHMARK(BM_SearchMode)->Unit(benchmark::kMillisecond);

void BM_TrackingMode(benchmark::State& state) {
  const vlp::GrayImageView view = frame().view();
  vlp::RoiExtractorConfig config;
  config.full_search_interval_frames = 1 << 30;  // tracking only
  vlp::RoiExtractor extractor(config);
  (void)extractor.extract(view);
  for (auto _ : state) benchmark::DoNotOptimize(extractor.extract(view));
  state.counters["tracking"] = extractor.tracking() ? 1 : 0;
}
BENCHMARK(BM_TrackingMode)->Unit(benchmark::kMillisecond);

// The default schedule: tracking with a full search every 15th frame.
void BM_DefaultSchedule(benchmark::State& state) {
  const vlp::GrayImageView view = frame().view();
  vlp::RoiExtractor extractor;
  for (auto _ : state) benchmark::DoNotOptimize(extractor.extract(view));
}
BENCHMARK(BM_DefaultSchedule)->Unit(benchmark::kMillisecond);

}  // namespace
