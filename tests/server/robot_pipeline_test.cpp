// RobotPipeline on a real worker pool with a rendered LED crop: every frame
// is solved with the yaw of its own rows, whether the samples came before
// the frames or interleaved with them, and whatever the drain finds queued.

#include "server/robot_pipeline.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

#include <boost/asio/thread_pool.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "server/pipeline_answers.h"
#include "server/robot_inputs.h"
#include "tools/loadgen/prepared_scene.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::server {
namespace {

using namespace std::chrono_literals;

class CollectingAnswers : public AnswerSink {
 public:
  void position(const PositionAnswer& answer) override {
    std::lock_guard lock(mutex_);
    positions_.push_back(answer);
    changed_.notify_all();
  }
  void no_fix(const NoFixAnswer& answer) override {
    std::lock_guard lock(mutex_);
    no_fixes_.push_back(answer);
    changed_.notify_all();
  }
  void refuse(const InputRefusal& refusal) override {
    std::lock_guard lock(mutex_);
    refusals_.push_back(refusal);
    changed_.notify_all();
  }
  // The positions received, once `count` answers have come (or the wait ran out).
  std::vector<PositionAnswer> positions(std::size_t count) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, 30s, [&] { return positions_.size() + no_fixes_.size() + refusals_.size() >= count; });
    return positions_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<PositionAnswer> positions_;
  std::vector<NoFixAnswer> no_fixes_;
  std::vector<InputRefusal> refusals_;
};

struct Param {
  v1::ImageEncoding encoding;
  bool samples_first;  // every sample before any frame (a fast replay), or interleaved (a live robot)
};

// Both crop encodings robots may send go through the same pipeline, and the
// answers come from the samples' stamps, not from when they arrived.
class RobotPipelineEncodings : public ::testing::TestWithParam<Param> {};

TEST_P(RobotPipelineEncodings, FramesAreSolvedWithTheYawOfTheirOwnRows) {
  const Expected<loadgen::PreparedScene> scene = loadgen::prepare_scene(1, 1, GetParam().encoding);
  ASSERT_TRUE(scene) << scene.error().message;
  const loadgen::PreparedStop& stop = scene->stops.front();

  boost::asio::thread_pool pool(1);
  Metrics metrics;
  auto slot = std::make_shared<BuildingMapSlot>();
  slot->set(MapSnapshot{std::make_shared<const LedMap>(scene->map), 1});
  auto answers = std::make_shared<CollectingAnswers>();
  RobotPipeline::Settings settings;
  settings.localizer.camera = scene->camera;
  settings.localizer.mount = scene->mount;
  settings.localizer.sync.policy = SyncPolicy::kInterpolate;
  settings.localizer.floor = FlatFloor{stop.truth.z_m, 0.01};
  settings.robot_id = "order-test";
  auto pipeline = RobotPipeline::create(pool.get_executor(), settings, slot, answers, metrics);
  ASSERT_TRUE(pipeline) << pipeline.error().message;

  // Yaw every 5 ms, held at the truth +-0.2 rad (alternating) over each
  // frame's 32 ms of rows and switching between frames, so a frame solved
  // with another frame's samples shows in the answer's yaw.
  constexpr int kFrames = 6;
  constexpr double kOffsetRad = 0.2;
  constexpr TimeNs kFramePeriodNs = 40'000'000;
  constexpr TimeNs kStart = 1'000'000'000;
  const auto yaw_of = [&](int i) { return stop.truth.yaw_rad + (i % 2 == 0 ? kOffsetRad : -kOffsetRad); };
  struct Input {
    TimeNs t_ns;
    int frame = -1;  // -1: a yaw sample
    double yaw_rad = 0.0;
  };
  std::vector<Input> samples, frames;
  for (int i = 0; i < kFrames; ++i) {
    const TimeNs t = kStart + i * kFramePeriodNs;
    frames.push_back({t, i, 0.0});
    for (TimeNs s = t - 2'000'000; s <= t + 33'000'000; s += 5'000'000) samples.push_back({s, -1, yaw_of(i)});
  }
  std::vector<Input> fed = samples;
  fed.insert(fed.end(), frames.begin(), frames.end());
  // Interleaved: a frame once its readout has ended; or every sample first.
  const bool first = GetParam().samples_first;
  std::stable_sort(fed.begin(), fed.end(), [&](const Input& a, const Input& b) {
    const TimeNs ka = a.frame >= 0 ? a.t_ns + 32'000'000 : (first ? 0 : a.t_ns);
    const TimeNs kb = b.frame >= 0 ? b.t_ns + 32'000'000 : (first ? 0 : b.t_ns);
    return ka < kb;
  });
  const auto now = RobotPipeline::Clock::now();
  for (const Input& in : fed) {
    if (in.frame < 0) {
      (*pipeline)->submit_yaw(YawSample{in.t_ns, in.yaw_rad}, now);
      continue;
    }
    EncodedFrame frame;
    frame.frame_id = static_cast<std::uint64_t>(in.frame + 1);
    frame.t_ns = in.t_ns;
    for (const v1::Crop& crop : stop.crops) {
      frame.crops.push_back(EncodedCrop{Roi{crop.roi_x(), crop.roi_y(), static_cast<int>(crop.width_px()),
                                            static_cast<int>(crop.height_px())},
                                        crop.encoding() == v1::IMAGE_ENCODING_PNG ? CropEncoding::kPng
                                                                                  : CropEncoding::kGray8SubZstd,
                                        crop.data()});
    }
    (*pipeline)->submit_frame(std::move(frame), now);
  }

  const std::vector<PositionAnswer> positions = answers->positions(kFrames);
  ASSERT_EQ(positions.size(), static_cast<std::size_t>(kFrames));
  for (const PositionAnswer& p : positions) {
    ASSERT_GE(p.frame_id, 1u);
    ASSERT_LE(p.frame_id, static_cast<std::uint64_t>(kFrames));
    EXPECT_EQ(p.fix.source, FixSource::kVlp);
    EXPECT_NEAR(p.fix.pose.yaw_rad, yaw_of(static_cast<int>(p.frame_id) - 1), 1e-6) << "frame " << p.frame_id;
  }
  EXPECT_EQ((*pipeline)->frames_dropped(), 0u);
  bool done = false;
  std::mutex done_mutex;
  std::condition_variable done_changed;
  (*pipeline)->finish([&] {
    std::lock_guard lock(done_mutex);
    done = true;
    done_changed.notify_all();
  });
  std::unique_lock lock(done_mutex);
  EXPECT_TRUE(done_changed.wait_for(lock, 30s, [&] { return done; }));
  lock.unlock();
  pool.join();
}

INSTANTIATE_TEST_SUITE_P(Crops, RobotPipelineEncodings,
                         ::testing::Values(Param{v1::IMAGE_ENCODING_PNG, false}, Param{v1::IMAGE_ENCODING_PNG, true},
                                           Param{v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD, false},
                                           Param{v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD, true}),
                         [](const ::testing::TestParamInfo<Param>& param_info) {
                           return std::string(param_info.param.encoding == v1::IMAGE_ENCODING_PNG ? "Png" : "Zstd") +
                                  (param_info.param.samples_first ? "SamplesFirst" : "Interleaved");
                         });

}  // namespace
}  // namespace vlp::server
