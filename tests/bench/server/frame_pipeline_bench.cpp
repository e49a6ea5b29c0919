// Where a server's time per frame goes: decoding a frame's crops (PNG, or
// GRAY8_SUB_ZSTD) and decode_frame on them, on the load generator's
// pre-rendered grid frames.
#include <benchmark/benchmark.h>

#include <utility>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"
#include "core/frame_decoder.h"
#include "server/crop_decoding.h"
#include "server/wire_inputs.h"
#include "tools/loadgen/prepared_scene.h"

namespace {

const vlp::loadgen::PreparedScene& scene() {
  static const vlp::loadgen::PreparedScene s = *vlp::loadgen::prepare_scene(4, 1, vlp::v1::IMAGE_ENCODING_PNG);
  return s;
}

const vlp::loadgen::PreparedScene& zstd_scene() {
  static const vlp::loadgen::PreparedScene s =
      *vlp::loadgen::prepare_scene(4, 1, vlp::v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD);
  return s;
}

// As the session hands a frame to its pipeline.
vlp::server::EncodedFrame frame_of(const vlp::loadgen::PreparedStop& stop) {
  vlp::v1::Frame frame;
  frame.set_frame_id(1);
  frame.set_t_ns(1'000'000'000);
  for (const auto& crop : stop.crops) *frame.add_crops() = crop;
  return vlp::server::from_wire(std::move(frame));
}

void BM_DecodeCrops(benchmark::State& state) {
  const vlp::server::EncodedFrame frame = frame_of(scene().stops[0]);
  for (auto _ : state) benchmark::DoNotOptimize(vlp::server::decode_crops(frame, 1u << 20));
  state.counters["bytes"] = static_cast<double>(scene().crop_bytes);
}
BENCHMARK(BM_DecodeCrops);

void BM_DecodeZstdCrops(benchmark::State& state) {
  const vlp::server::EncodedFrame frame = frame_of(zstd_scene().stops[0]);
  for (auto _ : state) benchmark::DoNotOptimize(vlp::server::decode_crops(frame, 1u << 20));
  state.counters["bytes"] = static_cast<double>(zstd_scene().crop_bytes);
}
BENCHMARK(BM_DecodeZstdCrops);

// What the robot pays on board per frame for either encoding (the same
// crops, decoded back from the prepared PNGs).
void encode_crops(benchmark::State& state, bool zstd) {
  const vlp::server::EncodedFrame frame = frame_of(scene().stops[0]);
  auto crops = vlp::server::decode_crops(frame, 1u << 20);
  const auto& decoded = crops.value();
  for (auto _ : state) {
    for (const vlp::GrayImage& image : decoded.images) {
      if (zstd) {
        benchmark::DoNotOptimize(vlp::encode_zstd_gray8(image.view()));
      } else {
        benchmark::DoNotOptimize(vlp::encode_png_gray8(image.view()));
      }
    }
  }
}
void BM_EncodePngCrops(benchmark::State& state) { encode_crops(state, false); }
void BM_EncodeZstdCrops(benchmark::State& state) { encode_crops(state, true); }
BENCHMARK(BM_EncodePngCrops);
BENCHMARK(BM_EncodeZstdCrops);

void BM_DecodeFrame(benchmark::State& state) {
  const vlp::server::EncodedFrame frame = frame_of(scene().stops[0]);
  auto crops = vlp::server::decode_crops(frame, 1u << 20);
  const auto& decoded = crops.value();
  for (auto _ : state) {
    benchmark::DoNotOptimize(vlp::decode_frame(decoded.frame, scene().camera, &scene().map));
  }
}
BENCHMARK(BM_DecodeFrame);

}  // namespace
