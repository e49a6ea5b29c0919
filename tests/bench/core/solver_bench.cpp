// Cost of one solve on a realistic view (2048x1536 sensor, tilted mount,
// distortion, moving robot): the solver's share of the <= 100 us budget
// for decoding and solving one 160x160 crop.

#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/multi_led_solver.h"
#include "core/single_led_solver.h"
#include "tests/core/solver_test_scene.h"

namespace vlp {
namespace {

std::vector<LedObservation> noisy_view(std::size_t led_count) {
  const CameraModel camera = test::scene_camera();
  const Mount mount = test::scene_mount();
  const Pose2 truth{1.45, 1.25, 0.0, 2.2};
  const Led leds[] = {test::scene_led(1, 1.0, 1.0), test::scene_led(2, 1.9, 1.1), test::scene_led(3, 1.4, 1.7),
                      test::scene_led(4, 2.0, 1.6)};
  std::mt19937 rng(1);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<LedObservation> out;
  for (std::size_t i = 0; i < led_count; ++i) {
    auto o = test::observe(camera, mount, truth, leds[i], Pose2{0.01, 0.0, 0.0, 0.012});
    o->u_px += o->centre_sigma_px * unit(rng);
    o->v_px += o->centre_sigma_px * unit(rng);
    o->diameter_px += o->diameter_sigma_px * unit(rng);
    out.push_back(*o);
  }
  return out;
}

void BM_SolveSingleLed(benchmark::State& state) {
  const CameraModel camera = test::scene_camera();
  const Mount mount = test::scene_mount();
  const LedObservation o = noisy_view(1).front();
  SingleLedOptions options;
  if (state.range(0) != 0) options.floor = FlatFloor{0.0, 0.01};
  for (auto _ : state) {
    auto fix = solve_single_led(o, YawMeasurement{2.212, 0.005}, camera, mount, options);
    benchmark::DoNotOptimize(fix);
  }
}
BENCHMARK(BM_SolveSingleLed)->ArgName("floor")->Arg(0)->Arg(1);

void BM_SolveMultiLed(benchmark::State& state) {
  const CameraModel camera = test::scene_camera();
  const Mount mount = test::scene_mount();
  const auto obs = noisy_view(static_cast<std::size_t>(state.range(0)));
  int iterations = 0;
  for (auto _ : state) {
    auto fix = solve_multi_led(obs, std::nullopt, camera, mount);
    iterations = fix->iterations;
    benchmark::DoNotOptimize(fix);
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_SolveMultiLed)->ArgName("leds")->Arg(2)->Arg(3)->Arg(4);

}  // namespace
}  // namespace vlp
