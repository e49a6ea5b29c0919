#pragma once
// Maps for the store's tests: `count` LEDs on a 2 m grid whose
// frequencies differ by 50 Hz, so any default validation passes, with a
// `salt` that changes every value so two maps are told apart field by field.

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "core/led_map.h"

namespace vlp::storage::testing {

inline LedMap grid_map(const std::string& building, int count, double salt = 0.0) {
  LedMap map;
  map.building = building;
  for (int i = 0; i < count; ++i) {
    Led led;
    led.id = static_cast<std::uint32_t>(1000 + 3 * i);
    led.frequency_hz = 1000.0 + 50.0 * i + salt;
    led.position_m = Eigen::Vector3d(2.0 * (i % 10) + salt * 0.01, 2.0 * (i / 10), 2.75 + salt * 0.001);
    led.diameter_m = 0.15 + salt * 0.0001;
    map.leds.push_back(led);
  }
  return map;
}

inline void expect_same_map(const LedMap& actual, const LedMap& expected) {
  EXPECT_EQ(actual.building, expected.building);
  ASSERT_EQ(actual.leds.size(), expected.leds.size());
  for (std::size_t i = 0; i < expected.leds.size(); ++i) {
    EXPECT_EQ(actual.leds[i].id, expected.leds[i].id) << i;
    EXPECT_EQ(actual.leds[i].frequency_hz, expected.leds[i].frequency_hz) << i;
    EXPECT_EQ(actual.leds[i].position_m, expected.leds[i].position_m) << i;
    EXPECT_EQ(actual.leds[i].diameter_m, expected.leds[i].diameter_m) << i;
  }
}

}  // namespace vlp::storage::testing
