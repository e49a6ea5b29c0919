// End to end: simulate tiny recordings, replay them through ROI extraction,
// decoding, synchronization and solving, and check the scores. Bounds are a
// few times looser than the targets (few frames), but any broken
// stage (wrong centre, wrong id, yaw at the wrong time, no odometry carry)
// moves the errors by centimetres to metres and fails them.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "recording/recording_reader.h"
#include "tools/eval/eval_case.h"
#include "tools/replay/replay.h"

namespace vlp {
namespace {

std::filesystem::path workdir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vlp-e2e-" + name + "-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  return dir;
}

eval::EvalCaseResult run(const eval::EvalCase& c, const std::filesystem::path& dir,
                         SyncPolicy sync = SyncPolicy::kInterpolate) {
  eval::EvalRunOptions options;
  options.seed = 3;
  options.workdir = dir;
  options.threads = 2;
  options.replay.sync = sync;
  auto r = eval::run_case(c, options);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r).value() : eval::EvalCaseResult{};
}

TEST(ReplayEndToEndTest, GridFullFramesIsAccurate) {
  const auto dir = workdir("grid");
  const auto r = run(eval::EvalCase{"grid", "grid", false, false, 2, {}, {}, {}}, dir);
  ASSERT_TRUE(r.score.positions && r.score.detections);
  const auto* vlp = r.score.positions->find("vlp");
  ASSERT_NE(vlp, nullptr);
  EXPECT_EQ(vlp->coverage, 1.0);
  EXPECT_LT(vlp->horizontal_error_cm.mean, 1.0);
  EXPECT_LT(vlp->horizontal_error_cm.max, 3.0);
  EXPECT_LT(vlp->yaw_error_deg.max, 2.0);
  EXPECT_EQ(r.score.detections->wrong_ids, 0u);
  EXPECT_EQ(r.score.detections->ids_on_non_leds, 0u);
  EXPECT_EQ(r.score.detections->fully_in_view_identified, r.score.detections->fully_in_view);
  EXPECT_LT(r.score.detections->abs_frequency_error_hz.median, 10.0);
  std::filesystem::remove_all(dir);
}

TEST(ReplayEndToEndTest, MovingRobotAlwaysHasAPosition) {
  const auto dir = workdir("moving");
  const auto r = run(eval::EvalCase{"moving", "moving", false, true, 60, {}, {}, {}}, dir);
  ASSERT_TRUE(r.score.positions);
  const auto* all = r.score.positions->find("all");
  ASSERT_NE(all, nullptr);
  // No position can precede the first fix; from then on every frame has one.
  EXPECT_GT(all->coverage, 0.5);
  EXPECT_EQ(all->coverage_after_first_fix, 1.0);
  EXPECT_LT(all->horizontal_error_cm.mean, 4.0);
  const auto* vlp = r.score.positions->find("vlp");
  ASSERT_NE(vlp, nullptr);
  EXPECT_LT(vlp->horizontal_error_cm.mean, 2.0);
  std::filesystem::remove_all(dir);
}

TEST(ReplayEndToEndTest, WorksWithoutOdometryOrTruthAndReportsBadImages) {
  const auto dir = workdir("bare");
  const auto r = run(eval::EvalCase{"grid", "grid", false, true, 1, {}, {}, {}}, dir);
  std::filesystem::remove(r.recording_dir / "odom.csv");
  std::filesystem::remove(r.recording_dir / "truth.csv");
  auto recording = read_recording(r.recording_dir);
  ASSERT_TRUE(recording.ok()) << recording.error().message;
  ASSERT_TRUE(recording->odom.empty() && recording->truth.empty());
  replay::ReplayOptions options;
  auto replayed = replay::replay_recording(*recording, options);
  ASSERT_TRUE(replayed.ok()) << replayed.error().message;
  EXPECT_EQ(replayed->stats.vlp_fixes, replayed->stats.frames);
  EXPECT_FALSE(replayed->detections.empty());

  // A truncated PNG: a clear error naming the image, not a crash.
  const std::string image = recording->frames.front().image;
  std::filesystem::resize_file(r.recording_dir / image, 40);
  auto broken = replay::replay_recording(*recording, options);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find(image), std::string::npos) << broken.error().message;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vlp
