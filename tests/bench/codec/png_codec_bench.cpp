// PNG cost for what robots send (160x160 LED crops) and what recordings
// store (2048x1536 frames), at the robots' fast level 1 and at level 6; and
// the GRAY8_SUB_ZSTD crop encoding beside it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"

namespace {

// A striped disc on a dark, slightly noisy background: compresses like a
// real LED crop (flat areas plus stripes), unlike pure noise or a flat image.
vlp::GrayImage striped_disc(int w, int h) {
  vlp::GrayImage image(w, h);
  std::uint32_t noise = 12345;
  const double cx = w / 2.0, cy = h / 2.0, r = std::min(w, h) / 3.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      noise = noise * 1664525u + 1013904223u;
      const double d = std::hypot(x - cx, y - cy);
      const bool on = d < r && (y / 7) % 2 == 0;
      image.at(x, y) = static_cast<std::uint8_t>((on ? 220 : 12) + (noise >> 29));
    }
  }
  return image;
}

void encode(benchmark::State& state) {
  const auto image = striped_disc(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const int level = static_cast<int>(state.range(2));
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto png = vlp::encode_png_gray8(image.view(), level);
    bytes = png->size();
    benchmark::DoNotOptimize(png);
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(image.pixels.size()));
}

void decode(benchmark::State& state) {
  const auto image = striped_disc(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto png = vlp::encode_png_gray8(image.view(), static_cast<int>(state.range(2)));
  for (auto _ : state) {
    auto decoded = vlp::decode_png_gray8(*png);
    benchmark::DoNotOptimize(decoded);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(image.pixels.size()));
}

void encode_zstd(benchmark::State& state) {
  const auto image = striped_disc(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const int level = static_cast<int>(state.range(2));
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto encoded = vlp::encode_zstd_gray8(image.view(), level);
    bytes = encoded->size();
    benchmark::DoNotOptimize(encoded);
  }
  state.counters["zstd_bytes"] = static_cast<double>(bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(image.pixels.size()));
}

void decode_zstd(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const auto image = striped_disc(w, h);
  const auto encoded = vlp::encode_zstd_gray8(image.view(), static_cast<int>(state.range(2)));
  for (auto _ : state) {
    auto decoded = vlp::decode_zstd_gray8(*encoded, w, h);
    benchmark::DoNotOptimize(decoded);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(image.pixels.size()));
}

BENCHMARK(encode)->Args({160, 160, 1})->Args({160, 160, 6})->Args({2048, 1536, 1})->Args({2048, 1536, 6})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(decode)->Args({160, 160, 1})->Args({2048, 1536, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(encode_zstd)->Args({160, 160, 1})->Args({160, 160, 3})->Unit(benchmark::kMicrosecond);
BENCHMARK(decode_zstd)->Args({160, 160, 1})->Unit(benchmark::kMicrosecond);

}  // namespace
