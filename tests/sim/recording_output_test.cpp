#include "sim/recording_output.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "recording/recording_reader.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace vlp::sim {
namespace {

namespace fs = std::filesystem;

class RecordingOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("vlp_sim_test_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  static Simulation tiny(const std::string& name, int frames, bool calibration_error = false) {
    ScenarioOptions o;
    o.size = frames;
    o.width_px = 256;
    o.height_px = 192;
    auto spec = make_scenario(name, o);
    EXPECT_TRUE(spec.ok()) << spec.error().message;
    SimulationOptions so;
    so.seed = 3;
    so.calibration_error = calibration_error;
    auto sim = Simulation::create(*spec, so);
    EXPECT_TRUE(sim.ok()) << sim.error().message;
    return std::move(*sim);
  }

  static std::string slurp(const fs::path& p) {
    std::string bytes(static_cast<std::size_t>(fs::file_size(p)), '\0');
    std::ifstream in(p, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
  }

  fs::path root_;
};

TEST_F(RecordingOutput, TinyGridReadsBack) {
  const Simulation sim = tiny("grid", 10);
  auto summary = write_recording(sim, root_ / "grid", OutputOptions{});
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  EXPECT_EQ(summary->frames, 10u);
  auto rec = read_recording(root_ / "grid");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_EQ(rec->frames.size(), 10u);
  ASSERT_TRUE(rec->map.has_value());
  EXPECT_EQ(rec->map->leds.size(), 3u);
  EXPECT_EQ(rec->meta.camera.width_px, 256);
  EXPECT_FALSE(rec->yaw.empty());
  EXPECT_FALSE(rec->odom.empty());
  EXPECT_FALSE(rec->truth.empty());
  EXPECT_EQ(rec->meta.extra["simulator"]["scenario"], "grid");
  auto image = load_frame_image(*rec, rec->frames[0]);
  ASSERT_TRUE(image.ok()) << image.error().message;
  EXPECT_EQ(image->width_px, 256);
}

TEST_F(RecordingOutput, CropsAreStoredWithTheirOffsets) {
  const Simulation sim = tiny("interference", 4);
  OutputOptions options;
  options.crops = true;
  auto summary = write_recording(sim, root_ / "crops", options);
  ASSERT_TRUE(summary.ok()) << summary.error().message;
  auto rec = read_recording(root_ / "crops");
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  ASSERT_GT(rec->frames.size(), 4u);  // several lights per frame
  for (const auto& row : rec->frames) {
    auto image = load_frame_image(*rec, row);
    ASSERT_TRUE(image.ok()) << image.error().message;
    EXPECT_LT(image->width_px, 256);
  }
}

TEST_F(RecordingOutput, SurveyHasSlamAndNoMap) {
  const Simulation sim = tiny("survey", 3);
  ASSERT_TRUE(write_recording(sim, root_ / "survey", OutputOptions{}).ok());
  RecordingReadOptions read_options;
  read_options.require_map = false;
  auto rec = read_recording(root_ / "survey", read_options);
  ASSERT_TRUE(rec.ok()) << rec.error().message;
  EXPECT_FALSE(rec->map.has_value());
  EXPECT_FALSE(rec->slam.empty());
  EXPECT_TRUE(fs::exists(root_ / "survey" / "reference-map.json"));
}

TEST_F(RecordingOutput, SameSeedSameBytesWhateverTheThreadCount) {
  const Simulation sim = tiny("moving", 6, true);
  OutputOptions one, two;
  two.threads = 2;
  ASSERT_TRUE(write_recording(sim, root_ / "a", one).ok());
  ASSERT_TRUE(write_recording(sim, root_ / "b", two).ok());
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root_ / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), root_ / "a");
    EXPECT_EQ(slurp(entry.path()), slurp(root_ / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 6u);
}

TEST_F(RecordingOutput, RefusesToOverwriteUnlessAsked) {
  const Simulation sim = tiny("fast-id", 2);
  ASSERT_TRUE(write_recording(sim, root_ / "r", OutputOptions{}).ok());
  EXPECT_FALSE(write_recording(sim, root_ / "r", OutputOptions{}).ok());
  OutputOptions overwrite;
  overwrite.overwrite = true;
  EXPECT_TRUE(write_recording(sim, root_ / "r", overwrite).ok());
}

TEST_F(RecordingOutput, RejectsBadOptions) {
  const Simulation sim = tiny("fast-id", 2);
  OutputOptions bad;
  bad.threads = 0;
  auto r = write_recording(sim, root_ / "x", bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("threads 0"), std::string::npos);
}

}  // namespace
}  // namespace vlp::sim
