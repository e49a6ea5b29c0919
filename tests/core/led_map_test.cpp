#include "core/led_map.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vlp {
namespace {

Led led(std::uint32_t id, double f_hz, double x, double y, double z = 2.73, double d = 0.15) {
  return Led{id, f_hz, Eigen::Vector3d(x, y, z), d};
}

LedMap grid() {
  return LedMap{"lab-a", {led(1, 1565.4, 1.2, 1.35), led(2, 2025.8, 3.4, 1.35), led(3, 2869.9, 5.6, 1.35)}};
}

void expect_error(const LedMap& map, const std::string& needle, const MapValidationOptions& options = {}) {
  const Status s = validate(map, options);
  ASSERT_FALSE(s.ok()) << needle;
  EXPECT_NE(s.error().message.find(needle), std::string::npos) << s.error().message;
}

TEST(LedMap, FindsById) {
  const LedMap map = grid();
  ASSERT_NE(map.find(2), nullptr);
  EXPECT_DOUBLE_EQ(map.find(2)->frequency_hz, 2025.8);
  EXPECT_EQ(map.find(7), nullptr);
}

TEST(LedMapValidate, AcceptsAGoodMap) { EXPECT_TRUE(validate(grid()).ok()); }

TEST(LedMapValidate, RejectsAnEmptyMap) { expect_error(LedMap{"lab-a", {}}, "no LEDs"); }

TEST(LedMapValidate, RejectsDuplicateIds) {
  LedMap map = grid();
  map.leds.push_back(led(2, 4919.8, 20.0, 0.0));
  expect_error(map, "LED id 2 appears more than once");
}

TEST(LedMapValidate, RejectsValuesOutsideTheirLimits) {
  LedMap map = grid();
  map.leds[1].frequency_hz = NAN;
  expect_error(map, "LED 2 frequency_hz");
  map = grid();
  map.leds[0].frequency_hz = 10.0;
  expect_error(map, "LED 1 frequency_hz 10.0");
  map = grid();
  map.leds[2].position_m.y() = INFINITY;
  expect_error(map, "LED 3 y inf");
  map = grid();
  map.leds[2].position_m.x() = 2e5;
  expect_error(map, "LED 3 x 200000");
  map = grid();
  map.leds[0].diameter_m = 0.0;
  expect_error(map, "LED 1 diameter_m 0.0");
}

TEST(LedMapValidate, RejectsCloseFrequenciesInOneView) {
  LedMap map = grid();
  map.leds.push_back(led(9, 2040.0, 4.0, 3.0));  // 14.2 Hz from LED 2, 1.8 m away
  const Status s = validate(map);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("LED 2"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("LED 9"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("2040"), std::string::npos) << s.error().message;
}

TEST(LedMapValidate, AllowsReusedFrequenciesOutOfView) {
  LedMap map = grid();
  map.leds.push_back(led(9, 2025.8, 3.4, 8.0));  // same as LED 2 but 6.65 m away
  EXPECT_TRUE(validate(map).ok());
  // ...unless the view is declared larger.
  expect_error(map, "LED 9", MapValidationOptions{7.0, 40.0});
}

TEST(LedMapValidate, ChecksPairsThatAreCloseInXButNotInY) {
  // Sorted by x these are neighbours; the y gap keeps them apart.
  LedMap map{"b", {led(1, 1000.0, 0.0, 0.0), led(2, 1000.0, 0.1, 50.0), led(3, 1010.0, 0.2, 1.0)}};
  expect_error(map, "LED 1 (1000.000000 Hz) and LED 3");
}

TEST(LedMapValidate, RejectsBadOptions) {
  expect_error(grid(), "same_view_distance_m", MapValidationOptions{-1.0, 40.0});
  expect_error(grid(), "min_frequency_separation_hz", MapValidationOptions{6.0, NAN});
}

}  // namespace
}  // namespace vlp
