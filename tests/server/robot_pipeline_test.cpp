// RobotPipeline on a real worker pool with a rendered LED crop: the
// localizer must see a robot's frames and samples in the order they arrived,
// whatever the drain finds queued when it runs.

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

#include "proto/framing.h"
#include "tools/loadgen/prepared_scene.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::server {
namespace {

using namespace std::chrono_literals;

class CollectingSink : public ReplySink {
 public:
  void deliver(std::vector<std::uint8_t> encoded_frame) override {
    std::lock_guard lock(mutex_);
    messages_.push_back(std::move(encoded_frame));
    changed_.notify_all();
  }
  // The Positions received, once `count` replies have come (or the wait ran out).
  std::vector<v1::Position> positions(std::size_t count) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, 30s, [&] { return messages_.size() >= count; });
    std::vector<v1::Position> out;
    for (const auto& m : messages_) {
      const std::span<const std::uint8_t, proto::kHeaderBytes> header_bytes(m.data(), proto::kHeaderBytes);
      const proto::HeaderResult header = proto::parse_header(header_bytes, proto::kDefaultMaxBodyBytes);
      if (!header.ok || header.header.type != proto::MessageType::kPosition) continue;
      v1::Position p;
      if (p.ParseFromArray(m.data() + proto::kHeaderBytes, static_cast<int>(header.header.body_bytes))) out.push_back(p);
    }
    return out;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::vector<std::uint8_t>> messages_;
};

v1::Yaw yaw_at(TimeNs t_ns, double yaw_rad) {
  v1::Yaw yaw;
  yaw.set_t_ns(t_ns);
  yaw.set_yaw_rad(yaw_rad);
  return yaw;
}

// Both crop encodings robots may send go through the same pipeline.
class RobotPipelineEncodings : public ::testing::TestWithParam<v1::ImageEncoding> {};

TEST_P(RobotPipelineEncodings, FramesAndSamplesAreUsedInArrivalOrder) {
  const Expected<loadgen::PreparedScene> scene = loadgen::prepare_scene(1, 1, GetParam());
  ASSERT_TRUE(scene) << scene.error().message;
  const loadgen::PreparedStop& stop = scene->stops.front();

  boost::asio::thread_pool pool(1);
  Metrics metrics;
  auto slot = std::make_shared<BuildingMapSlot>();
  slot->set(MapSnapshot{std::make_shared<const LedMap>(scene->map), 1});
  auto sink = std::make_shared<CollectingSink>();
  RobotPipeline::Settings settings;
  settings.localizer.camera = scene->camera;
  settings.localizer.mount = scene->mount;
  settings.localizer.sync.policy = SyncPolicy::kLatest;  // the newest yaw when the frame is processed
  settings.localizer.floor = FlatFloor{stop.truth.z_m, 0.01};
  settings.robot_id = "order-test";
  auto pipeline = RobotPipeline::create(pool.get_executor(), settings, slot, sink, metrics);
  ASSERT_TRUE(pipeline) << pipeline.error().message;

  // Each frame comes between a yaw sample before it and one after it; the
  // yaw it must be solved with is the one before. The samples step 0.4 rad
  // at every frame (0.2 rad off the truth in alternating directions) and
  // hold still in between, so the yaw rate across a frame's own samples is
  // zero and a mix-up shows in the answer's yaw.
  constexpr int kFrames = 6;
  constexpr double kOffsetRad = 0.2;
  const auto yaw_before = [&](int i) { return stop.truth.yaw_rad + (i % 2 == 0 ? kOffsetRad : -kOffsetRad); };
  const auto now = RobotPipeline::Clock::now();
  TimeNs t_ns = 1'000'000'000;
  std::vector<double> expected_yaw;
  for (int i = 0; i < kFrames; ++i) {
    const double before = yaw_before(i);
    (*pipeline)->submit_yaw(yaw_at(t_ns, before), now);
    v1::Frame frame;
    frame.set_frame_id(static_cast<std::uint64_t>(i + 1));
    frame.set_t_ns(t_ns + 1'000'000);
    frame.set_sensor_width_px(static_cast<std::uint32_t>(scene->camera.width_px));
    frame.set_sensor_height_px(static_cast<std::uint32_t>(scene->camera.height_px));
    for (const v1::Crop& crop : stop.crops) *frame.add_crops() = crop;
    (*pipeline)->submit_frame(frame, now);
    (*pipeline)->submit_yaw(yaw_at(t_ns + 2'000'000, yaw_before(i + 1)), now);
    expected_yaw.push_back(before);
    t_ns += 33'000'000;
  }

  const std::vector<v1::Position> positions = sink->positions(kFrames);
  ASSERT_EQ(positions.size(), static_cast<std::size_t>(kFrames));
  for (const v1::Position& p : positions) {
    ASSERT_GE(p.frame_id(), 1u);
    ASSERT_LE(p.frame_id(), static_cast<std::uint64_t>(kFrames));
    EXPECT_EQ(p.source(), v1::POSITION_SOURCE_VLP);
    EXPECT_NEAR(p.yaw_rad(), expected_yaw[p.frame_id() - 1], 1e-6) << "frame " << p.frame_id();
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
                         ::testing::Values(v1::IMAGE_ENCODING_PNG, v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD),
                         [](const ::testing::TestParamInfo<v1::ImageEncoding>& param_info) {
                           return param_info.param == v1::IMAGE_ENCODING_PNG ? std::string("Png") : std::string("Zstd");
                         });

}  // namespace
}  // namespace vlp::server
