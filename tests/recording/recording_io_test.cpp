// RecordingWriter -> read_recording -> load_frame_image, and the reader's
// errors on folders a writer of another tool might produce.
#include <limits>

#include <gtest/gtest.h>

#include "codec/png_file.h"
#include "recording/map_file.h"
#include "recording/recording_json.h"
#include "recording/recording_reader.h"
#include "recording/recording_writer.h"
#include "recording/text_file.h"
#include "temp_dir.h"

namespace vlp {
namespace {

using test::TempDir;
using test::write_text;

RecordingMeta small_meta() {
  RecordingMeta meta;
  meta.building = "lab-a";
  meta.camera.width_px = 64;
  meta.camera.height_px = 48;
  meta.camera.fx_px = 70.0;
  meta.camera.fy_px = 70.0;
  meta.camera.cx_px = 31.5;
  meta.camera.cy_px = 23.5;
  meta.camera.line_time_s = 2e-5;
  meta.camera.exposure_s = 5e-5;
  meta.mount.translation_m = Eigen::Vector3d(0.05, 0.0, 0.2);
  meta.extra["simulator"] = {{"seed", 7}};
  return meta;
}

LedMap small_map() {
  LedMap map;
  map.building = "lab-a";
  map.leds.push_back(Led{1, 1565.4, Eigen::Vector3d(1.2, 1.35, 2.73), 0.15});
  map.leds.push_back(Led{2, 2400.0, Eigen::Vector3d(3.2, 1.35, 2.73), 0.15});
  return map;
}

GrayImage pattern(int w, int h, int seed) {
  GrayImage image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image.at(x, y) = static_cast<std::uint8_t>(x * 3 + y * 5 + seed);
  return image;
}

TEST(RecordingIo, WrittenRecordingReadsBackWithImages) {
  TempDir dir;
  const auto rec_dir = dir.path() / "rec";
  {
    auto writer = RecordingWriter::create(rec_dir, small_meta(), small_map());
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE(writer->write_frame(1'000'000'000, pattern(64, 48, 0).view()));
    // Two crops of the next frame share its time.
    ASSERT_TRUE(writer->write_frame(1'033'000'000, pattern(10, 8, 1).view(), 54, 40));
    ASSERT_TRUE(writer->write_frame(1'033'000'000, pattern(5, 5, 2).view(), 3, 4));
    ASSERT_TRUE(writer->append_yaw({1'000'000'000, 0.0123, YawSource::kOdom}));
    ASSERT_TRUE(writer->append_yaw({1'010'000'000, 0.0125, YawSource::kOdom}));
    ASSERT_TRUE(writer->append_odom({1'000'000'000, 0.5, 0.25, 0.01, 0.3, 0.02}));
    ASSERT_TRUE(writer->append_truth({1'000'000'000, 1.2, 1.3, 0.2, 0.0123}));
    EXPECT_EQ(writer->frames_written(), 3u);
    ASSERT_TRUE(writer->close());
    EXPECT_FALSE(writer->append_yaw({2'000'000'000, 0.0, YawSource::kOdom}));
  }
  EXPECT_FALSE(std::filesystem::exists(rec_dir / "slam.csv"));  // never appended to

  auto rec = read_recording(rec_dir);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ(rec->meta.building, "lab-a");
  EXPECT_EQ(rec->meta.extra["simulator"]["seed"], 7);
  ASSERT_TRUE(rec->map);
  EXPECT_EQ(rec->map->leds.size(), 2u);
  ASSERT_EQ(rec->frames.size(), 3u);
  EXPECT_EQ(rec->frames[1].roi_x, 54);
  EXPECT_EQ(rec->frames[1].roi_y, 40);
  EXPECT_EQ(rec->frames[2].image, "images/000002.png");
  ASSERT_EQ(rec->yaw.size(), 2u);
  EXPECT_EQ(rec->odom.size(), 1u);
  EXPECT_EQ(rec->truth.size(), 1u);
  EXPECT_TRUE(rec->slam.empty());

  auto crop = load_frame_image(*rec, rec->frames[1]);
  ASSERT_TRUE(crop) << crop.error().message;
  EXPECT_EQ(crop->pixels, pattern(10, 8, 1).pixels);
}

TEST(RecordingIo, WriterRefusesWhatTheReaderWouldReject) {
  TempDir dir;
  auto writer = RecordingWriter::create(dir.path(), small_meta());
  ASSERT_TRUE(writer) << writer.error().message;
  ASSERT_TRUE(writer->write_frame(100, pattern(4, 4, 0).view()));
  const Status back = writer->write_frame(99, pattern(4, 4, 0).view());
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "images/000001.png"));  // no orphan image
  const Status too_big = writer->write_frame(200, pattern(10, 10, 0).view(), 60, 0);
  ASSERT_FALSE(too_big);
  EXPECT_NE(too_big.error().message.find("wrong image size"), std::string::npos);
  EXPECT_FALSE(writer->append_yaw({5, std::numeric_limits<double>::infinity(), YawSource::kImu}));
  ASSERT_TRUE(writer->close());

  auto again = RecordingWriter::create(dir.path(), small_meta());
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message.find("already holds a recording"), std::string::npos);
  RecordingWriterOptions overwrite;
  overwrite.overwrite = true;
  EXPECT_TRUE(RecordingWriter::create(dir.path(), small_meta(), std::nullopt, overwrite));
}

class HandWrittenRecording : public ::testing::Test {
 protected:
  void SetUp() override {
    auto json = recording_json_to_string(small_meta());
    ASSERT_TRUE(json);
    write_text(dir_.path() / "recording.json", *json);
    write_text(dir_.path() / "map.json", map_to_json(small_map()));
    write_text(dir_.path() / "frames.csv", "t_ns,image,roi_x,roi_y\n1000,images/a.png,0,0\n");
    write_text(dir_.path() / "yaw.csv", "t_ns,yaw_rad,source\n1000,0.5,imu\n");
    std::filesystem::create_directories(dir_.path() / "images");
    ASSERT_TRUE(write_png_file(dir_.path() / "images/a.png", pattern(64, 48, 0).view()));
  }
  TempDir dir_;
};

TEST_F(HandWrittenRecording, Reads) {
  auto rec = read_recording(dir_.path());
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_TRUE(load_frame_image(*rec, rec->frames[0]));
}

TEST_F(HandWrittenRecording, MissingRequiredFilesAreNamed) {
  std::filesystem::remove(dir_.path() / "yaw.csv");
  auto no_yaw = read_recording(dir_.path());
  ASSERT_FALSE(no_yaw);
  EXPECT_EQ(no_yaw.error().code, ErrorCode::kNotFound);
  EXPECT_EQ(no_yaw.error().message, (dir_.path() / "yaw.csv").string() + ": required file is missing");
  RecordingReadOptions survey;
  survey.require_yaw = false;
  survey.require_map = false;
  std::filesystem::remove(dir_.path() / "map.json");
  auto rec = read_recording(dir_.path(), survey);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_FALSE(rec->map);
  EXPECT_TRUE(rec->yaw.empty());
  auto no_map = read_recording(dir_.path(), RecordingReadOptions{true, false});
  ASSERT_FALSE(no_map);
  EXPECT_NE(no_map.error().message.find("map.json: required file is missing"), std::string::npos);

  std::filesystem::remove(dir_.path() / "frames.csv");
  auto no_frames = read_recording(dir_.path(), survey);
  ASSERT_FALSE(no_frames);
  EXPECT_NE(no_frames.error().message.find("frames.csv: required file is missing"), std::string::npos);
  std::filesystem::remove(dir_.path() / "recording.json");
  EXPECT_NE(read_recording(dir_.path(), survey).error().message.find("recording.json: required file is missing"),
            std::string::npos);
  EXPECT_EQ(read_recording(dir_.path() / "nope").error().code, ErrorCode::kNotFound);
}

TEST_F(HandWrittenRecording, BadRowsInOptionalFilesStillFail) {
  write_text(dir_.path() / "truth.csv", "t_ns,x,y,z,yaw\n1,0,0,0,0\n2,0,nan,0,0\n");
  auto rec = read_recording(dir_.path());
  ASSERT_FALSE(rec);
  EXPECT_EQ(rec.error().message,
            (dir_.path() / "truth.csv").string() + " line 3, field y: 'nan' is not a finite number");
}

TEST_F(HandWrittenRecording, EmptyMapFails) {
  write_text(dir_.path() / "map.json", R"({"format":"vlp-map","version":1,"building":"lab-a","leds":[]})");
  auto rec = read_recording(dir_.path());
  ASSERT_FALSE(rec);
  EXPECT_NE(rec.error().message.find("map.json: field 'leds': empty"), std::string::npos) << rec.error().message;
}

TEST_F(HandWrittenRecording, WrongImageSizeIsAnError) {
  ASSERT_TRUE(write_png_file(dir_.path() / "images/a.png", pattern(65, 48, 0).view()));
  auto rec = read_recording(dir_.path());
  ASSERT_TRUE(rec);
  auto image = load_frame_image(*rec, rec->frames[0]);
  ASSERT_FALSE(image);
  EXPECT_EQ(image.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(image.error().message.find("wrong image size: 65x48 at roi (0, 0) does not fit the 64x48 sensor"),
            std::string::npos)
      << image.error().message;

  // A crop that fits by size but not at its offset.
  ASSERT_TRUE(write_png_file(dir_.path() / "images/a.png", pattern(10, 10, 0).view()));
  FrameRow shifted = rec->frames[0];
  shifted.roi_y = 40;
  EXPECT_NE(load_frame_image(*rec, shifted).error().message.find("wrong image size"), std::string::npos);
  shifted.roi_y = 38;
  EXPECT_TRUE(load_frame_image(*rec, shifted));
}

TEST_F(HandWrittenRecording, TruncatedAndCorruptImagesAreErrorsNamingTheFile) {
  auto read = read_text_file(dir_.path() / "images/a.png", 1 << 20);
  ASSERT_TRUE(read);
  const std::string png = *read;
  write_text(dir_.path() / "images/a.png", png.substr(0, png.size() / 2));
  auto rec = read_recording(dir_.path());
  ASSERT_TRUE(rec);
  auto truncated = load_frame_image(*rec, rec->frames[0]);
  ASSERT_FALSE(truncated);
  EXPECT_EQ(truncated.error().code, ErrorCode::kParseError);
  EXPECT_NE(truncated.error().message.find("a.png: PNG: "), std::string::npos) << truncated.error().message;

  write_text(dir_.path() / "images/a.png", "not a png at all");
  auto garbage = load_frame_image(*rec, rec->frames[0]);
  ASSERT_FALSE(garbage);
  EXPECT_NE(garbage.error().message.find("signature"), std::string::npos);

  std::filesystem::remove(dir_.path() / "images/a.png");
  EXPECT_EQ(load_frame_image(*rec, rec->frames[0]).error().code, ErrorCode::kNotFound);
}

TEST_F(HandWrittenRecording, CallerBuiltRowsCannotEscapeTheFolder) {
  auto rec = read_recording(dir_.path());
  ASSERT_TRUE(rec);
  FrameRow escape{1, "../recording.json", 0, 0};
  auto image = load_frame_image(*rec, escape);
  ASSERT_FALSE(image);
  EXPECT_NE(image.error().message.find("'..' leaves the recording's folder"), std::string::npos);
}

}  // namespace
}  // namespace vlp
