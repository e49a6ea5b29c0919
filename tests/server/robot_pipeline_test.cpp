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
  std::size_t answered() {
    std::lock_guard lock(mutex_);
    return positions_.size() + no_fixes_.size();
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

EncodedFrame frame_of(const loadgen::PreparedStop& stop, std::uint64_t id, TimeNs t_ns) {
  EncodedFrame frame;
  frame.frame_id = id;
  frame.t_ns = t_ns;
  for (const v1::Crop& crop : stop.crops) {
    frame.crops.push_back(EncodedCrop{
        Roi{crop.roi_x(), crop.roi_y(), static_cast<int>(crop.width_px()), static_cast<int>(crop.height_px())},
        crop.encoding() == v1::IMAGE_ENCODING_PNG ? CropEncoding::kPng : CropEncoding::kGray8SubZstd, crop.data()});
  }
  return frame;
}

// The scene's map in a slot, and settings for its camera and first stop.
std::shared_ptr<BuildingMapSlot> map_slot(const loadgen::PreparedScene& scene) {
  auto slot = std::make_shared<BuildingMapSlot>();
  slot->set(MapSnapshot{std::make_shared<const LedMap>(scene.map), 1});
  return slot;
}
RobotPipeline::Settings settings_for(const loadgen::PreparedScene& scene, const std::string& robot_id) {
  RobotPipeline::Settings settings;
  settings.localizer.camera = scene.camera;
  settings.localizer.mount = scene.mount;
  settings.localizer.sync.policy = SyncPolicy::kInterpolate;
  settings.localizer.floor = FlatFloor{scene.stops.front().truth.z_m, 0.01};
  settings.robot_id = robot_id;
  return settings;
}

void finish_and_wait(RobotPipeline& pipeline) {
  bool done = false;
  std::mutex done_mutex;
  std::condition_variable done_changed;
  pipeline.finish([&] {
    std::lock_guard lock(done_mutex);
    done = true;
    done_changed.notify_all();
  });
  std::unique_lock lock(done_mutex);
  EXPECT_TRUE(done_changed.wait_for(lock, 30s, [&] { return done; }));
}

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
  auto answers = std::make_shared<CollectingAnswers>();
  auto pipeline =
      RobotPipeline::create(pool.get_executor(), settings_for(*scene, "order-test"), map_slot(*scene), answers, metrics);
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
      (*pipeline)->submit_yaw(YawSample{in.t_ns, in.yaw_rad}, now, (*pipeline)->generation());
      continue;
    }
    (*pipeline)->submit_frame(frame_of(stop, static_cast<std::uint64_t>(in.frame + 1), in.t_ns), now,
                              (*pipeline)->generation());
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
  finish_and_wait(**pipeline);
  pool.join();
}

// A robot's connection drops and its SDK reconnects, resending its recent
// samples and unanswered frames (robot_continuity.h): the parked pipeline,
// attached to the new session, skips what it already used, answers a
// resent frame it answered before again, leaves a still waiting one to its
// answer, ignores the old session's late inputs, and every frame is solved
// with the yaw of its own rows, as in an unbroken session.
TEST(RobotPipelineReconnect, AResumedPipelineAnswersAsAnUnbrokenSession) {
  const Expected<loadgen::PreparedScene> scene = loadgen::prepare_scene(1, 1, v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD);
  ASSERT_TRUE(scene) << scene.error().message;
  const loadgen::PreparedStop& stop = scene->stops.front();
  boost::asio::thread_pool pool(1);
  Metrics metrics;
  auto before = std::make_shared<CollectingAnswers>();
  const RobotPipeline::Settings settings = settings_for(*scene, "reconnect-test");
  auto created = RobotPipeline::create(pool.get_executor(), settings, map_slot(*scene), before, metrics);
  ASSERT_TRUE(created) << created.error().message;
  RobotPipeline& pipeline = **created;
  EXPECT_TRUE(pipeline.continues(settings));
  RobotPipeline::Settings other = settings;
  other.localizer.sync.policy = SyncPolicy::kLatest;
  EXPECT_FALSE(pipeline.continues(other));

  // Yaw at +-0.2 rad from the truth, switching between frames (as above).
  constexpr TimeNs kFramePeriodNs = 40'000'000;
  constexpr TimeNs kStart = 1'000'000'000;
  const auto yaw_of = [&](int i) { return stop.truth.yaw_rad + (i % 2 == 0 ? 0.2 : -0.2); };
  const auto frame_t = [&](int i) { return kStart + i * kFramePeriodNs; };
  const auto send_samples = [&](int i, RobotPipeline::Generation g) {
    const auto now = RobotPipeline::Clock::now();
    for (TimeNs s = frame_t(i) - 2'000'000; s <= frame_t(i) + 33'000'000; s += 5'000'000) {
      pipeline.submit_yaw(YawSample{s, yaw_of(i)}, now, g);
    }
  };
  const auto send_frame = [&](int i, RobotPipeline::Generation g) {
    pipeline.submit_frame(frame_of(stop, static_cast<std::uint64_t>(i + 1), frame_t(i)), RobotPipeline::Clock::now(),
                          g);
  };
  // First connection: frames 0-2 with their samples, frame 3 without them
  // (its yaw was still on board when the link dropped).
  const RobotPipeline::Generation first = pipeline.generation();
  for (int i = 0; i < 3; ++i) {
    send_samples(i, first);
    send_frame(i, first);
  }
  ASSERT_EQ(before->positions(3).size(), 3u);
  send_frame(3, first);
  // The link drops just after frame 3 came in.
  pipeline.detach();

  // The SDK saw only frame 0's answer: it resends frames 1-3 and the samples
  // of frames 1-2, then goes on with frame 3's samples and frames 4-5.
  auto after = std::make_shared<CollectingAnswers>();
  const RobotPipeline::Generation second = pipeline.attach(after);
  EXPECT_NE(second, first);
  send_frame(6, first);  // the old session's late input: ignored
  for (int i = 1; i < 3; ++i) send_samples(i, second);
  for (int i = 1; i < 4; ++i) send_frame(i, second);
  for (int i = 3; i < 6; ++i) {
    send_samples(i, second);
    if (i > 3) send_frame(i, second);
  }
  // Frames 1 and 2 answered again, 3, 4 and 5 for the first time.
  const std::vector<PositionAnswer> positions = after->positions(5);
  ASSERT_EQ(positions.size(), 5u);
  std::vector<std::uint64_t> ids;
  for (const PositionAnswer& p : positions) {
    ids.push_back(p.frame_id);
    EXPECT_NEAR(p.fix.pose.yaw_rad, yaw_of(static_cast<int>(p.frame_id) - 1), 1e-6) << "frame " << p.frame_id;
  }
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::uint64_t>{2, 3, 4, 5, 6}));
  // Two frames and frames 1-2's samples (8 each) were resent copies.
  EXPECT_EQ(metrics.resent_inputs_skipped.load(), 3u + 16u);
  finish_and_wait(pipeline);
  EXPECT_EQ(after->answered(), 5u);  // frame 7 (the stale input) never existed
  EXPECT_EQ(pipeline.unanswered_frames(), 0u);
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
