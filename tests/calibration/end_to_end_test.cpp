// A small simulated survey through the whole offline path: vlp_sim renders
// and writes the recording, survey_from_recording decodes it, the
// accumulator builds the map, and it is compared with the simulator's
// reference map. Bounds, not exact values: the images carry sensor noise.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "calibration/map_comparison.h"
#include "calibration/recording_survey.h"
#include "calibration/survey_map_file.h"
#include "calibration/survey_picture.h"
#include "recording/map_file.h"
#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace vlp::calibration {
namespace {

namespace fs = std::filesystem;

// 9 s of the standard survey at half resolution (the disc is ~65 px):
// the robot passes under the first LED or two.
constexpr int kFrames = 270;

class SurveyEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("vlp_calibration_e2e_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    sim::ScenarioOptions so;
    so.size = kFrames;
    so.width_px = 1024;
    so.height_px = 768;
    auto spec = sim::make_scenario("survey", so);
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto simulation = sim::Simulation::create(*spec, sim::SimulationOptions{});
    ASSERT_TRUE(simulation.ok()) << simulation.error().message;
    sim::OutputOptions out;
    out.crops = true;  // small files; the decoder sees what a robot would send
    out.threads = 2;
    auto written = sim::write_recording(*simulation, survey_dir(), out);
    ASSERT_TRUE(written.ok()) << written.error().message;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static fs::path survey_dir() { return *root_ / "survey"; }

  static Recording read() {
    RecordingReadOptions o;
    o.require_map = false;
    o.require_yaw = false;
    auto rec = read_recording(survey_dir(), o);
    EXPECT_TRUE(rec.ok()) << rec.error().message;
    return std::move(*rec);
  }

  static SurveyOptions options() {
    SurveyOptions o;
    o.building = "sim";
    o.led_diameter_m = 0.15;
    return o;
  }

  static fs::path* root_;
};

fs::path* SurveyEndToEnd::root_ = nullptr;

TEST_F(SurveyEndToEnd, FindsTheLedsItPassedWithinBounds) {
  const Recording rec = read();
  ASSERT_FALSE(rec.map.has_value());  // a survey has no map.json
  RecordingSurveyOptions decode;
  decode.threads = 2;
  std::size_t progress_calls = 0;
  decode.progress = [&](std::size_t done, std::size_t total) {
    ++progress_calls;
    EXPECT_LE(done, total);
  };
  RecordingDecodeStats stats;
  auto acc = survey_from_recording(rec, decode, &stats);
  ASSERT_TRUE(acc.ok()) << acc.error().message;
  EXPECT_GT(progress_calls, 0u);
  EXPECT_GT(stats.crops, 0u);
  auto result = acc->finish(options());
  ASSERT_TRUE(result.ok()) << result.error().message;

  auto reference = read_map_file(survey_dir() / "reference-map.json");
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  auto c = compare_maps(result->map, *reference);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_GE(c->matches.size(), 2u);
  EXPECT_TRUE(c->unmatched_survey_ids.empty()) << "invented an LED";
  EXPECT_LE(c->frequency_error_hz.max_abs, 5.0);
  for (const LedMatch& m : c->matches) {
    // No alignment with a single LED; the frames are the same in the simulator.
    const Led* truth = reference->find(m.reference_id);
    const Led* found = nullptr;
    for (const Led& l : result->map.leds)
      if (l.id == m.survey_id) found = &l;
    ASSERT_NE(found, nullptr);
    EXPECT_LT((found->position_m - truth->position_m).head<2>().norm(), 0.03) << m.reference_id;
    EXPECT_NEAR(found->position_m.z(), truth->position_m.z(), 0.05) << m.reference_id;
  }

  // The map file with its statistics reads back as an ordinary map.
  const fs::path map_path = *root_ / "map.json";
  ASSERT_TRUE(write_survey_map(map_path, *result).ok());
  auto back = read_map_file(map_path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->leds.size(), result->map.leds.size());
  const fs::path png = *root_ / "survey.png";
  ASSERT_TRUE(write_survey_picture(png, *result, &*reference, &*c).ok());
  EXPECT_GT(fs::file_size(png), 1000u);
}

TEST_F(SurveyEndToEnd, ThreadCountDoesNotChangeTheMap) {
  const Recording rec = read();
  RecordingSurveyOptions one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = survey_from_recording(rec, one);
  auto b = survey_from_recording(rec, two);
  ASSERT_TRUE(a.ok() && b.ok());
  auto ra = a->finish(options());
  auto rb = b->finish(options());
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_EQ(map_to_json(ra->map), map_to_json(rb->map));
}

TEST_F(SurveyEndToEnd, MissingOrMisalignedSlamIsNamed) {
  Recording rec = read();
  Recording no_slam = rec;
  no_slam.slam.clear();
  auto a = survey_from_recording(no_slam, RecordingSurveyOptions{});
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().code, ErrorCode::kNotFound);
  EXPECT_NE(a.error().message.find("slam.csv"), std::string::npos) << a.error().message;

  Recording other_clock = rec;
  for (PoseRow& p : other_clock.slam) p.t_ns += 3'600'000'000'000;
  auto b = survey_from_recording(other_clock, RecordingSurveyOptions{});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("do not cover the frames"), std::string::npos) << b.error().message;
}

}  // namespace
}  // namespace vlp::calibration
