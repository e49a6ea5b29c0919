// Cost of the per-robot stages after decoding: matching a frame with yaw,
// carrying a fix with odometry, and the whole localizer step for one and for
// two LEDs (synchronize + solve + anchor odometry).

#include <memory>

#include <benchmark/benchmark.h>

#include "core/dead_reckoning.h"
#include "core/frame_decoder.h"
#include "core/robot_localizer.h"
#include "core/solver_common.h"
#include "core/yaw_synchronizer.h"

namespace vlp {
namespace {

constexpr TimeNs kMs = 1'000'000;

CameraModel camera() {
  CameraModel c;
  c.width_px = 2048;
  c.height_px = 1536;
  c.fx_px = c.fy_px = 2196.0;
  c.cx_px = 1023.5;
  c.cy_px = 767.5;
  c.line_time_s = 2e-5;
  c.exposure_s = 5e-5;
  return c;
}

void BM_YawSyncInterpolate(benchmark::State& state) {
  SyncConfig config;
  config.policy = SyncPolicy::kInterpolate;
  auto sync = YawSynchronizer::create(config).value();
  TimeNs t = 0;
  FrameKey key = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sync.push_yaw({t, 0.001 * static_cast<double>(key % 1000)}));
    auto r = sync.request(key++, t - 2 * kMs);
    benchmark::DoNotOptimize(r);
    t += 5 * kMs;
  }
}
BENCHMARK(BM_YawSyncInterpolate);

void BM_DeadReckoningPredict(benchmark::State& state) {
  auto dr = DeadReckoning::create({}).value();
  for (int i = 0; i < 4000; ++i) (void)dr.add({i * 10 * kMs, Pose2{0.005 * i, 0.0, 0.0, 0.0}, 0.5, 0.0});
  PoseEstimate fix;
  fix.t_ns = 1000 * kMs;
  fix.covariance = Covariance6::Identity() * 1e-4;
  (void)dr.set_fix(fix);
  TimeNs t = 1000 * kMs;
  for (auto _ : state) {
    auto p = dr.predict(t);
    benchmark::DoNotOptimize(p);
    t = t >= 39000 * kMs ? 1000 * kMs : t + 7 * kMs;
  }
}
BENCHMARK(BM_DeadReckoningPredict);

void BM_LocalizerStep(benchmark::State& state) {
  const int leds = static_cast<int>(state.range(0));
  auto map = std::make_shared<LedMap>();
  map->leds = {Led{1, 1565.4, Eigen::Vector3d(1.2, 1.35, 2.73), 0.15},
               Led{2, 2500.0, Eigen::Vector3d(1.8, 1.10, 2.73), 0.15}};
  LocalizerConfig config;
  config.camera = camera();
  config.sync.policy = SyncPolicy::kLatest;
  auto localizer = RobotLocalizer::create(config, map).value();
  const Pose2 pose{1.0, 1.0, 0.0, 0.1};
  std::vector<DecodedLight> lights;
  for (int i = 0; i < leds; ++i) {
    const auto p = predict_observation(config.camera, config.mount, pose, map->leds[static_cast<std::size_t>(i)]);
    DecodedLight l;
    l.detection.kind = LightKind::kModulated;
    l.detection.u_px = p->centre_px.x();
    l.detection.v_px = p->centre_px.y();
    l.detection.diameter_px = p->diameter_px;
    l.detection.frequency_hz = map->leds[static_cast<std::size_t>(i)].frequency_hz;
    l.detection.confidence = 1.0;
    lights.push_back(l);
  }
  TimeNs t = 0;
  for (auto _ : state) {
    (void)localizer.add_yaw({t, 0.1});
    (void)localizer.add_odometry({t, pose, 0.0, 0.0});
    (void)localizer.add_frame(FrameLights{t, lights, {}});
    auto out = localizer.take_outputs();
    benchmark::DoNotOptimize(out);
    t += 33 * kMs;
  }
}
BENCHMARK(BM_LocalizerStep)->Arg(1)->Arg(2);

}  // namespace
}  // namespace vlp
