// End to end under the two kinds of real LED the Luxapose photos show
// (sim/led_models.h), so that CI covers them without the photos: a few of
// the grid's stops under bare LEDs (saturated cores in halos that carry the
// stripes, read by core/bloom_stripes.h) and under diffused bulbs, rendered
// at full size, replayed and scored. The figures of vlp-eval's bloom and
// bulb cases (50 frames; docs/evaluation.md) with looser bounds.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tools/eval/eval_case.h"

namespace vlp {
namespace {

// Two stops of five frames: a few seconds each on a shared 2-core machine.
constexpr int kFrames = 10;

eval::EvalCaseResult run(const std::string& scenario) {
  eval::EvalRunOptions options;
  options.seed = 2;
  options.workdir = std::filesystem::temp_directory_path() /
                    ("vlp-real-leds-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  options.threads = 2;
  auto r = eval::run_case(eval::EvalCase{scenario, scenario, false, false, kFrames, {}, {}, {}}, options);
  std::filesystem::remove_all(options.workdir);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r).value() : eval::EvalCaseResult{};
}

void expect_every_frame_fixed_and_every_led_identified(const eval::EvalCaseResult& r) {
  ASSERT_TRUE(r.score.positions && r.score.detections);
  const evaluation::DetectionScore& d = *r.score.detections;
  EXPECT_EQ(d.wrong_ids, 0u);
  EXPECT_EQ(d.ids_on_non_leds, 0u);
  EXPECT_GE(d.fully_in_view, static_cast<std::size_t>(kFrames));  // one LED fully in view at every stop
  EXPECT_EQ(d.fully_in_view_identified, d.fully_in_view);
  EXPECT_LT(d.abs_frequency_error_hz.median, 5.0);
  const auto* vlp = r.score.positions->find("vlp");
  ASSERT_NE(vlp, nullptr);
  EXPECT_EQ(vlp->coverage, 1.0);
  EXPECT_LT(vlp->horizontal_error_cm.mean, 1.0);
  EXPECT_LT(vlp->horizontal_error_cm.max, 2.0);
}

TEST(RealLedCasesTest, BareLedsAreReadAcrossTheirHalos) {
  expect_every_frame_fixed_and_every_led_identified(run("bloom"));
}

TEST(RealLedCasesTest, DiffusedBulbsAreReadAsDiscs) {
  expect_every_frame_fixed_and_every_led_identified(run("bulb"));
}

}  // namespace
}  // namespace vlp
