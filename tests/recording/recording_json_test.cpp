#include "recording/recording_json.h"

#include <gtest/gtest.h>

namespace vlp {
namespace {

constexpr const char* kExample = R"({
  "format": "vlp-recording",
  "version": 1,
  "building": "lab-a",
  "camera": {
    "width": 2048, "height": 1536,
    "fx": 2196.0, "fy": 2196.0, "cx": 1023.5, "cy": 767.5,
    "distortion": [0.0, 0.0, 0.0, 0.0, 0.0],
    "line_time_s": 2.0e-5,
    "exposure_s": 5.0e-5
  },
  "mount": {
    "translation": [0.05, 0.0, 0.20],
    "rotation": [[1,0,0],[0,1,0],[0,0,1]]
  },
  "simulator": {"seed": 42, "scenario": "grid"}
})";

std::string example_with(std::string_view from, std::string_view to) {
  std::string text = kExample;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string parse_error_of(const std::string& text) {
  auto meta = parse_recording_json(text, "rec/recording.json");
  EXPECT_FALSE(meta) << text;
  return meta ? std::string() : meta.error().message;
}

TEST(RecordingJson, ParsesTheFormatsExampleKeepingUnknownKeys) {
  auto meta = parse_recording_json(kExample, "recording.json");
  ASSERT_TRUE(meta) << meta.error().message;
  EXPECT_EQ(meta->building, "lab-a");
  EXPECT_EQ(meta->camera.width_px, 2048);
  EXPECT_EQ(meta->camera.height_px, 1536);
  EXPECT_DOUBLE_EQ(meta->camera.fx_px, 2196.0);
  EXPECT_DOUBLE_EQ(meta->camera.cy_px, 767.5);
  EXPECT_DOUBLE_EQ(meta->camera.line_time_s, 2.0e-5);
  EXPECT_DOUBLE_EQ(meta->camera.exposure_s, 5.0e-5);
  EXPECT_DOUBLE_EQ(meta->mount.translation_m.z(), 0.20);
  EXPECT_TRUE(meta->mount.rotation.isIdentity());
  ASSERT_TRUE(meta->extra.contains("simulator"));
  EXPECT_EQ(meta->extra["simulator"]["seed"], 42);
  EXPECT_FALSE(meta->extra.contains("camera"));
}

TEST(RecordingJson, RoundTripsIncludingExtraKeys) {
  auto meta = parse_recording_json(kExample, "recording.json");
  ASSERT_TRUE(meta);
  meta->camera.distortion = {-0.1, 0.01, 1e-4, -2e-4, 0.001};
  meta->mount.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // 90 degrees about z
  auto text = recording_json_to_string(*meta);
  ASSERT_TRUE(text) << text.error().message;
  auto back = parse_recording_json(*text, "written.json");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->building, meta->building);
  EXPECT_EQ(back->camera.distortion, meta->camera.distortion);
  EXPECT_EQ(back->camera.fx_px, meta->camera.fx_px);
  EXPECT_EQ(back->mount.rotation, meta->mount.rotation);
  EXPECT_EQ(back->mount.translation_m, meta->mount.translation_m);
  EXPECT_EQ(back->extra, meta->extra);
}

TEST(RecordingJson, ErrorsNameFileAndField) {
  EXPECT_EQ(parse_error_of(example_with("\"fx\": 2196.0", "\"fx\": \"2196\"")),
            "rec/recording.json: field 'camera.fx': expected a number, got string");
  EXPECT_EQ(parse_error_of(example_with("\"fx\": 2196.0, ", "")), "rec/recording.json: field 'camera.fx': missing");
  EXPECT_EQ(parse_error_of(example_with("[0.0, 0.0, 0.0, 0.0, 0.0]", "[0.0, 0.0]")),
            "rec/recording.json: field 'camera.distortion': expected 5 numbers, got 2");
  EXPECT_EQ(parse_error_of(example_with("\"width\": 2048", "\"width\": 2048.5")),
            "rec/recording.json: field 'camera.width': expected an integer, got 2048.5");
  EXPECT_EQ(parse_error_of(example_with("[0.05, 0.0, 0.20]", "[0.05, null, 0.20]")),
            "rec/recording.json: field 'mount.translation': element 1: expected a number, got null");
  EXPECT_EQ(parse_error_of(example_with("[[1,0,0],[0,1,0],[0,0,1]]", "[[1,0,0],[0,1,0]]")),
            "rec/recording.json: field 'mount.rotation': expected 3 rows of 3 numbers, got 2 rows");
  EXPECT_EQ(parse_error_of(example_with("[0,0,1]]", "[0,0]]")),
            "rec/recording.json: field 'mount.rotation[2]': expected 3 numbers, got 2");
  EXPECT_EQ(parse_error_of(example_with("\"version\": 1", "\"version\": \"1\"")),
            "rec/recording.json: field 'version': expected an integer, got string");
  EXPECT_EQ(parse_error_of(example_with("\"camera\": {", "\"camera\": 5, \"x\": {")),
            "rec/recording.json: field 'camera': expected an object, got number");
}

TEST(RecordingJson, CoreValidationRunsOnCameraAndMount) {
  const std::string camera = parse_error_of(example_with("\"fy\": 2196.0", "\"fy\": -1"));
  EXPECT_NE(camera.find("rec/recording.json: camera: camera fy"), std::string::npos) << camera;
  const std::string mount = parse_error_of(example_with("[[1,0,0],[0,1,0],[0,0,1]]", "[[2,0,0],[0,1,0],[0,0,1]]"));
  EXPECT_NE(mount.find("rec/recording.json: mount: "), std::string::npos) << mount;
}

TEST(RecordingJson, WriterRefusesAnInvalidCamera) {
  RecordingMeta meta;
  EXPECT_FALSE(recording_json_to_string(meta));  // zero-sized default camera
}

}  // namespace
}  // namespace vlp
