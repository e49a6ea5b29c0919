// Frames per second of the simulator at 2048x1536: rendering alone, and
// rendering plus PNG encoding (zlib level 1), on the grid and interference
// scenarios (one LED vs. a dozen lights in view). items_per_second = frames/s.

#include <cstdlib>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "codec/png_codec.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace {

const vlp::sim::Simulation& simulation(const char* name) {
  static std::map<std::string, vlp::sim::Simulation> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    vlp::sim::ScenarioOptions o;
    o.size = 60;
    auto spec = vlp::sim::make_scenario(name, o);
    if (!spec.ok()) std::abort();
    auto sim = vlp::sim::Simulation::create(*spec, vlp::sim::SimulationOptions{});
    if (!sim.ok()) std::abort();
    it = cache.emplace(name, std::move(*sim)).first;
  }
  return it->second;
}

void render(benchmark::State& state, const char* name, bool encode) {
  const auto& sim = simulation(name);
  vlp::sim::RenderScratch scratch;
  vlp::sim::RenderedFrame frame;
  std::size_t k = 0, bytes = 0;
  for (auto _ : state) {
    sim.render_frame(k++ % sim.frame_count(), scratch, frame);
    if (encode) {
      auto png = vlp::encode_png_gray8(frame.image.view(), 1);
      if (!png.ok()) state.SkipWithError("encode failed");
      bytes += png->size();
    }
    benchmark::DoNotOptimize(frame.image.pixels.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  if (encode) state.counters["png_kB"] = static_cast<double>(bytes) / 1024.0 / static_cast<double>(state.iterations());
}

void BM_RenderGrid(benchmark::State& s) { render(s, "grid", false); }
void BM_RenderGridPng(benchmark::State& s) { render(s, "grid", true); }
void BM_RenderInterference(benchmark::State& s) { render(s, "interference", false); }
void BM_RenderInterferencePng(benchmark::State& s) { render(s, "interference", true); }
void BM_RenderMoving(benchmark::State& s) { render(s, "moving", false); }

BENCHMARK(BM_RenderGrid)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderGridPng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderInterference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderInterferencePng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderMoving)->Unit(benchmark::kMillisecond);

}  // namespace
