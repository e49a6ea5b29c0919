// Where a server's time per frame goes: PNG decoding of a frame's crops and
// decode_frame on them, on the load generator's pre-rendered grid frames.
#include <benchmark/benchmark.h>

#include <variant>

#include "core/frame_decoder.h"
#include "server/crop_decoding.h"
#include "tools/loadgen/prepared_scene.h"

namespace {

const vlp::loadgen::PreparedScene& scene() {
  static const vlp::loadgen::PreparedScene s = *vlp::loadgen::prepare_scene(4, 1);
  return s;
}

vlp::v1::Frame frame_of(const vlp::loadgen::PreparedStop& stop) {
  vlp::v1::Frame frame;
  frame.set_frame_id(1);
  frame.set_t_ns(1'000'000'000);
  for (const auto& crop : stop.crops) *frame.add_crops() = crop;
  return frame;
}

void BM_DecodeCrops(benchmark::State& state) {
  const vlp::v1::Frame frame = frame_of(scene().stops[0]);
  for (auto _ : state) benchmark::DoNotOptimize(vlp::server::decode_crops(frame, 1u << 20));
}
BENCHMARK(BM_DecodeCrops);

void BM_DecodeFrame(benchmark::State& state) {
  const vlp::v1::Frame frame = frame_of(scene().stops[0]);
  auto crops = vlp::server::decode_crops(frame, 1u << 20);
  const auto& decoded = std::get<vlp::server::DecodedCrops>(crops);
  for (auto _ : state) {
    benchmark::DoNotOptimize(vlp::decode_frame(decoded.frame, scene().camera, &scene().map));
  }
}
BENCHMARK(BM_DecodeFrame);

}  // namespace
