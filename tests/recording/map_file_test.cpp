#include "recording/map_file.h"

#include <gtest/gtest.h>

#include "temp_dir.h"

namespace vlp {
namespace {

constexpr const char* kExample = R"({
  "format": "vlp-map",
  "version": 1,
  "building": "lab-a",
  "leds": [
    {"id": 1, "frequency_hz": 1565.4, "x": 1.20, "y": 1.35, "z": 2.73, "diameter_m": 0.15},
    {"id": 2, "frequency_hz": 2000.0, "x": 4.20, "y": 1.35, "z": 2.73, "diameter_m": 0.15, "note": "kept out"}
  ],
  "vendor": {"anything": true}
})";

// The example with `from` replaced by `to` (once), to make one field wrong.
std::string example_with(std::string_view from, std::string_view to) {
  std::string text = kExample;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string parse_error_of(const std::string& text) {
  auto map = parse_map_json(text, "lab/map.json");
  EXPECT_FALSE(map) << text;
  return map ? std::string() : map.error().message;
}

TEST(MapFile, ParsesTheFormatsExampleIgnoringUnknownKeys) {
  auto map = parse_map_json(kExample, "map.json");
  ASSERT_TRUE(map) << map.error().message;
  EXPECT_EQ(map->building, "lab-a");
  ASSERT_EQ(map->leds.size(), 2u);
  EXPECT_EQ(map->leds[0].id, 1u);
  EXPECT_DOUBLE_EQ(map->leds[0].frequency_hz, 1565.4);
  EXPECT_DOUBLE_EQ(map->leds[0].position_m.x(), 1.20);
  EXPECT_DOUBLE_EQ(map->leds[0].position_m.y(), 1.35);
  EXPECT_DOUBLE_EQ(map->leds[0].position_m.z(), 2.73);
  EXPECT_DOUBLE_EQ(map->leds[0].diameter_m, 0.15);
}

TEST(MapFile, RoundTripsExactly) {
  LedMap map;
  map.building = "hall \"B\"";
  map.leds.push_back(Led{7, 1565.4, Eigen::Vector3d(0.1 + 0.2, -1.0 / 3.0, 2.73), 0.15});
  map.leds.push_back(Led{4000000000u, 4919.8, Eigen::Vector3d(10, 20, 3), 0.2});
  auto back = parse_map_json(map_to_json(map), "m.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->building, map.building);
  ASSERT_EQ(back->leds.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back->leds[i].id, map.leds[i].id);
    EXPECT_EQ(back->leds[i].frequency_hz, map.leds[i].frequency_hz);
    EXPECT_EQ(back->leds[i].position_m, map.leds[i].position_m);
    EXPECT_EQ(back->leds[i].diameter_m, map.leds[i].diameter_m);
  }
}

TEST(MapFile, ErrorsNameFileLedAndField) {
  EXPECT_EQ(parse_error_of(example_with("\"diameter_m\": 0.15}", "\"diameter_m\": \"big\"}")),
            "lab/map.json: leds[0] (id 1): field 'diameter_m': expected a number, got string");
  EXPECT_EQ(parse_error_of(example_with(", \"z\": 2.73, \"diameter_m\": 0.15, \"note\"", ", \"note\"")),
            "lab/map.json: leds[1] (id 2): field 'z': missing");
  EXPECT_EQ(parse_error_of(example_with("\"id\": 2", "\"id\": 2.5")),
            "lab/map.json: leds[1]: field 'id': expected an integer, got 2.5");
  EXPECT_EQ(parse_error_of(example_with("\"id\": 2", "\"id\": -2")),
            "lab/map.json: leds[1]: field 'id': -2 is outside 0..4294967295");
  // nlohmann refuses numbers that overflow a double while parsing.
  EXPECT_NE(parse_error_of(example_with("\"x\": 4.20", "\"x\": 1e400")).find("lab/map.json: not valid JSON"),
            std::string::npos);
  EXPECT_EQ(parse_error_of(example_with("\"vlp-map\"", "\"vlp-recording\"")),
            "lab/map.json: field 'format': 'vlp-recording', expected 'vlp-map'");
  EXPECT_EQ(parse_error_of(example_with("\"version\": 1", "\"version\": 2")),
            "lab/map.json: field 'version': unsupported version 2 (this reader knows 1)");
  EXPECT_EQ(parse_error_of(example_with("\"building\": \"lab-a\",", "")), "lab/map.json: field 'building': missing");
  EXPECT_EQ(parse_error_of("[1, 2]"), "lab/map.json: expected an object, got array");
}

TEST(MapFile, EmptyMapIsAnError) {
  const std::string text = R"({"format": "vlp-map", "version": 1, "building": "b", "leds": []})";
  EXPECT_EQ(parse_error_of(text), "lab/map.json: field 'leds': empty (a map needs at least one LED)");
}

TEST(MapFile, DuplicateIdsAreAnError) {
  const std::string message = parse_error_of(example_with("\"id\": 2", "\"id\": 1"));
  EXPECT_NE(message.find("lab/map.json: "), std::string::npos) << message;
  EXPECT_NE(message.find("LED id 1 appears more than once"), std::string::npos) << message;
}

TEST(MapFile, CoreValidationRunsOnTheResult) {
  // Parses fine but the frequency is below kMinLedFrequencyHz.
  const std::string message = parse_error_of(example_with("1565.4", "10"));
  EXPECT_NE(message.find("lab/map.json: LED 1 frequency_hz"), std::string::npos) << message;
}

TEST(MapFile, SyntaxErrorsAndDeepNestingAreParseErrors) {
  auto broken = parse_map_json("{\"format\": \"vlp-map\",\n \"version\": 1,,}", "m.json");
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.error().code, ErrorCode::kParseError);
  EXPECT_NE(broken.error().message.find("m.json: not valid JSON"), std::string::npos);
  EXPECT_NE(broken.error().message.find("line 2"), std::string::npos) << broken.error().message;

  auto deep = parse_map_json(std::string(100000, '['), "m.json");
  ASSERT_FALSE(deep);
  EXPECT_EQ(deep.error().code, ErrorCode::kLimitExceeded);
}

TEST(MapFile, WritesAtomicallyAndReadsBack) {
  test::TempDir dir;
  auto map = parse_map_json(kExample, "map.json");
  ASSERT_TRUE(map);
  ASSERT_TRUE(write_map_file(dir.path() / "map.json", *map));
  auto back = read_map_file(dir.path() / "map.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->leds.size(), 2u);
  // Only the map itself is left: the temporary file was renamed over it.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);

  LedMap empty;
  empty.building = "b";
  EXPECT_FALSE(write_map_file(dir.path() / "empty.json", empty));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "empty.json"));

  auto missing = read_map_file(dir.path() / "nope.json");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace vlp
