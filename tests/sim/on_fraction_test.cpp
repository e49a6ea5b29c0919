#include "sim/on_fraction.h"

#include <gtest/gtest.h>

#include "sim/light_source.h"

namespace vlp::sim {
namespace {

// 1 kHz: on during [0, 0.5) ms of every 1 ms period when the phase is 0.
constexpr SquareWave kWave{1000.0, 0.0};
constexpr double kMs = 1e-3;

TEST(OnFraction, WindowFullyOnIsOne) { EXPECT_DOUBLE_EQ(on_fraction(kWave, 0.1 * kMs, 0.2 * kMs), 1.0); }

TEST(OnFraction, WindowFullyOffIsZero) { EXPECT_DOUBLE_EQ(on_fraction(kWave, 0.6 * kMs, 0.3 * kMs), 0.0); }

TEST(OnFraction, WindowStraddlingFallingEdge) {
  // [0.4, 0.6] ms: on for 0.1 of 0.2 ms.
  EXPECT_NEAR(on_fraction(kWave, 0.4 * kMs, 0.2 * kMs), 0.5, 1e-12);
  // [0.3, 0.6] ms: on for 0.2 of 0.3 ms.
  EXPECT_NEAR(on_fraction(kWave, 0.3 * kMs, 0.3 * kMs), 2.0 / 3.0, 1e-12);
}

TEST(OnFraction, WindowStraddlingRisingEdge) {
  // [0.9, 1.15] ms: off 0.1, on 0.15.
  EXPECT_NEAR(on_fraction(kWave, 0.9 * kMs, 0.25 * kMs), 0.6, 1e-12);
}

TEST(OnFraction, WholePeriodsGiveHalf) {
  EXPECT_NEAR(on_fraction(kWave, 0.25 * kMs, 3.0 * kMs), 0.5, 1e-12);
  EXPECT_NEAR(on_fraction(kWave, 0.77 * kMs, 1.0 * kMs), 0.5, 1e-12);
}

TEST(OnFraction, SeveralPeriodsAndAPart) {
  // [0, 2.7] ms: two whole periods (1 ms on) plus [2, 2.7] (0.5 ms on).
  EXPECT_NEAR(on_time_s(kWave, 0.0, 2.7 * kMs), 1.5 * kMs, 1e-15);
  EXPECT_NEAR(on_fraction(kWave, 0.0, 2.7 * kMs), 1.5 / 2.7, 1e-12);
}

TEST(OnFraction, PhaseShiftsTheWave) {
  const SquareWave shifted{1000.0, 0.2 * kMs};  // on during [0.2, 0.7) ms
  EXPECT_DOUBLE_EQ(on_fraction(shifted, 0.1 * kMs, 0.1 * kMs), 0.0);
  EXPECT_NEAR(on_fraction(shifted, 0.1 * kMs, 0.2 * kMs), 0.5, 1e-12);
  EXPECT_NEAR(on_fraction(shifted, 0.65 * kMs, 0.1 * kMs), 0.5, 1e-12);
}

TEST(OnFraction, PreciseLateInALongRecording) {
  // 10^6 periods in, the same window straddling the falling edge.
  EXPECT_NEAR(on_fraction(kWave, 1000.0 + 0.4 * kMs, 0.2 * kMs), 0.5, 1e-6);
}

TEST(OnFraction, InstantaneousSample) {
  EXPECT_DOUBLE_EQ(on_fraction(kWave, 0.25 * kMs, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(on_fraction(kWave, 0.75 * kMs, 0.0), 0.0);
}

TEST(OnFraction, OnTimeOfEmptyOrReversedWindowIsZero) {
  EXPECT_DOUBLE_EQ(on_time_s(kWave, 0.3 * kMs, 0.3 * kMs), 0.0);
  EXPECT_DOUBLE_EQ(on_time_s(kWave, 0.3 * kMs, 0.1 * kMs), 0.0);
}

TEST(LightOnFraction, OutageRemovesLight) {
  LightSource led;
  led.diameter_m = 0.15;
  led.modulation = kWave;
  led.off = {OffInterval{0.45 * kMs, 10.0}};
  // [0.3, 0.6] ms: on in [0.3, 0.45) only, then switched off.
  EXPECT_NEAR(light_on_fraction(led, 0.3 * kMs, 0.3 * kMs), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(light_on_fraction(led, 1.0, 0.2 * kMs), 0.0);
  EXPECT_NEAR(light_on_fraction(led, 10.0 + 0.1 * kMs, 0.2 * kMs), 1.0, 1e-9);
}

TEST(LightOnFraction, UnmodulatedIsAlwaysOnOutsideOutages) {
  LightSource lamp;
  lamp.diameter_m = 0.2;
  EXPECT_NEAR(light_on_fraction(lamp, 0.123, 50e-6), 1.0, 1e-9);
  lamp.off = {OffInterval{1.0, 2.0}};
  EXPECT_NEAR(light_on_fraction(lamp, 0.9999, 0.0002), 0.5, 1e-9);
}

}  // namespace
}  // namespace vlp::sim
