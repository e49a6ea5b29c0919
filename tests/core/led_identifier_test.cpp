#include "core/led_identifier.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace vlp {
namespace {

// The calibration paper's Table 1 frequencies, plus 1565.4 Hz reused by a
// distant LED (id 11, 30 m away), as map.json allows.
LedMap table1_map() {
  LedMap m;
  m.building = "lab-a";
  m.leds = {{1, 1565.4, {1.2, 1.35, 2.73}, 0.15},
            {2, 2025.8, {3.5, 1.35, 2.73}, 0.15},
            {3, 2869.9, {5.8, 1.35, 2.73}, 0.15},
            {4, 4919.8, {3.5, 2.5, 2.73}, 0.15},
            {11, 1565.4, {31.2, 1.35, 2.73}, 0.15}};
  return m;
}

TEST(LedIdentifier, MatchesWithinToleranceAndReportsTheError) {
  const LedMap map = table1_map();
  const IdMatch m = identify(2031.0, 1.0, map);
  EXPECT_EQ(m.outcome, IdOutcome::kMatched);
  EXPECT_EQ(m.led_id, 2u);
  EXPECT_NEAR(m.error_hz, 5.2, 1e-9);
  EXPECT_EQ(identify(4905.0, 2.0, map).led_id, 4u);
}

TEST(LedIdentifier, NoMatchOutsideTolerance) {
  const LedMap map = table1_map();
  const IdMatch m = identify(2100.0, 1.0, map);
  EXPECT_EQ(m.outcome, IdOutcome::kNoMatch);
  EXPECT_NEAR(m.error_hz, 2100.0 - 2025.8, 1e-9);  // to the nearest LED
  // The paper's 800 Hz miss of the 4.92 kHz LED must not become a match.
  EXPECT_EQ(identify(4119.8, 5.0, map).outcome, IdOutcome::kNoMatch);
}

TEST(LedIdentifier, ToleranceGrowsWithSigmaUpToItsCap) {
  const LedMap map = table1_map();
  IdentifierConfig config;  // 20 Hz, 3 sigma, capped at 60 Hz
  EXPECT_EQ(identify(2055.8, 1.0, map, config).outcome, IdOutcome::kNoMatch);
  EXPECT_EQ(identify(2055.8, 12.0, map, config).outcome, IdOutcome::kMatched);
  EXPECT_EQ(identify(2095.8, 100.0, map, config).outcome, IdOutcome::kNoMatch);
}

TEST(LedIdentifier, TwoLedsWithinToleranceAreAmbiguous) {
  LedMap map = table1_map();
  map.leds.push_back({5, 2040.0, {8.0, 1.35, 2.73}, 0.15});
  const IdMatch m = identify(2033.0, 1.0, map);
  EXPECT_EQ(m.outcome, IdOutcome::kAmbiguous);
  EXPECT_EQ(m.led_id, 0u);
}

TEST(LedIdentifier, ReusedFrequencyIsAmbiguousWithoutHintAndResolvedByPosition) {
  const LedMap map = table1_map();
  EXPECT_EQ(identify(1566.0, 1.0, map).outcome, IdOutcome::kAmbiguous);
  const PositionHint near_1{Eigen::Vector2d(1.0, 1.0), 6.0};
  const PositionHint near_11{Eigen::Vector2d(30.0, 2.0), 6.0};
  EXPECT_EQ(identify(1566.0, 1.0, map, {}, near_1).led_id, 1u);
  EXPECT_EQ(identify(1566.0, 1.0, map, {}, near_11).led_id, 11u);
  const PositionHint nowhere{Eigen::Vector2d(15.0, 20.0), 3.0};
  EXPECT_EQ(identify(1566.0, 1.0, map, {}, nowhere).outcome, IdOutcome::kNoMatch);
}

TEST(LedIdentifier, InvalidFrequenciesAndEmptyMapNeverMatch) {
  const LedMap map = table1_map();
  for (double f : {std::nan(""), std::numeric_limits<double>::infinity(), 0.0, -2025.8}) {
    EXPECT_EQ(identify(f, 1.0, map).outcome, IdOutcome::kNoMatch) << f;
  }
  EXPECT_EQ(identify(2025.8, std::nan(""), map).led_id, 2u);  // sigma ignored
  EXPECT_EQ(identify(2025.8, 1.0, LedMap{}).outcome, IdOutcome::kNoMatch);
}

TEST(LedIdentifier, IdentifyAllNamesOnlyModulatedLights) {
  const LedMap map = table1_map();
  std::vector<Detection> dets(4);
  dets[0].kind = LightKind::kModulated;
  dets[0].frequency_hz = 2869.0;
  dets[0].frequency_sigma_hz = 1.0;
  // An unmodulated lamp whose (meaningless) frequency field matches LED 3.
  dets[1].kind = LightKind::kUnmodulated;
  dets[1].frequency_hz = 2869.9;
  dets[1].led_id = 3;  // stale: must be cleared
  dets[2].kind = LightKind::kCutOff;
  dets[2].frequency_hz = 4919.8;
  dets[3].kind = LightKind::kModulated;
  dets[3].frequency_hz = 3300.0;
  identify_all(dets, map);
  EXPECT_EQ(dets[0].led_id, std::optional<std::uint32_t>(3u));
  EXPECT_FALSE(dets[1].led_id);
  EXPECT_FALSE(dets[2].led_id);
  EXPECT_FALSE(dets[3].led_id);
}

TEST(LedIdentifier, OneLedMatchedByTwoDiscsOfAFrameIsRefused) {
  const LedMap map = table1_map();
  std::vector<Detection> dets(2);
  for (Detection& d : dets) {
    d.kind = LightKind::kModulated;
    d.frequency_hz = 2026.0;
  }
  identify_all(dets, map);
  EXPECT_FALSE(dets[0].led_id);
  EXPECT_FALSE(dets[1].led_id);
}

TEST(LedIdentifier, OutcomeNames) {
  EXPECT_STREQ(to_string(IdOutcome::kMatched), "matched");
  EXPECT_STREQ(to_string(IdOutcome::kAmbiguous), "ambiguous");
}

}  // namespace
}  // namespace vlp
