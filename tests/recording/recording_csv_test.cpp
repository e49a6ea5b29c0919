#include "recording/recording_csv.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "temp_dir.h"

namespace vlp {
namespace {

using test::TempDir;

std::string error_of(const Error& e) { return e.message; }

TEST(FramesCsv, ReadsTheFormatsExample) {
  auto rows = parse_frames_csv("t_ns,image,roi_x,roi_y\n1000000000,images/000000.png,0,0\n", "frames.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 1u);
  EXPECT_EQ((*rows)[0].t_ns, 1000000000);
  EXPECT_EQ((*rows)[0].image, "images/000000.png");
}

TEST(FramesCsv, CropsOfOneFrameShareItsTimeButTimeMayNotGoBack) {
  EXPECT_TRUE(parse_frames_csv("t_ns,image,roi_x,roi_y\n5,a.png,0,0\n5,b.png,10,20\n6,c.png,0,0\n", "frames.csv"));
  auto back = parse_frames_csv("t_ns,image,roi_x,roi_y\n5,a.png,0,0\n4,b.png,0,0\n", "frames.csv");
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  EXPECT_EQ(error_of(back.error()),
            "frames.csv line 3, field t_ns: 4 is before the previous row's 5 (rows must be in time order)");
}

TEST(FramesCsv, RejectsImagePathsOutsideTheRecording) {
  for (const char* path : {"../x.png", "images/../../x.png", "/etc/passwd", "C:/x.png", "images\\a.png", "images//a.png",
                           "./a.png", "images/"}) {
    auto rows = parse_frames_csv(std::string("t_ns,image,roi_x,roi_y\n1,") + path + ",0,0\n", "frames.csv");
    ASSERT_FALSE(rows) << path;
    EXPECT_NE(rows.error().message.find("frames.csv line 2, field image: "), std::string::npos)
        << rows.error().message;
  }
  auto empty = parse_frames_csv("t_ns,image,roi_x,roi_y\n1,,0,0\n", "frames.csv");
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("empty path"), std::string::npos);
}

TEST(FramesCsv, RejectsNegativeRoiAndNonIntegers) {
  auto negative = parse_frames_csv("t_ns,image,roi_x,roi_y\n1,a.png,-1,0\n", "frames.csv");
  ASSERT_FALSE(negative);
  EXPECT_EQ(negative.error().message, "frames.csv line 2, field roi_x: -1 is not a pixel offset >= 0");
  auto fractional = parse_frames_csv("t_ns,image,roi_x,roi_y\n1,a.png,0,2.5\n", "frames.csv");
  ASSERT_FALSE(fractional);
  EXPECT_EQ(fractional.error().message, "frames.csv line 2, field roi_y: '2.5' is not an integer");
  auto bad_time = parse_frames_csv("t_ns,image,roi_x,roi_y\n1,a.png,0,0\n\nabc,b.png,0,0\n", "frames.csv");
  ASSERT_FALSE(bad_time);
  EXPECT_EQ(bad_time.error().message, "frames.csv line 4, field t_ns: 'abc' is not an integer");
  auto negative_time = parse_frames_csv("t_ns,image,roi_x,roi_y\n-1,a.png,0,0\n", "frames.csv");
  ASSERT_FALSE(negative_time);
  EXPECT_NE(negative_time.error().message.find("field t_ns: -1 is negative"), std::string::npos);
}

TEST(YawCsv, RejectsNanInfUnknownSourceAndRepeatedTimes) {
  EXPECT_TRUE(parse_yaw_csv("t_ns,yaw_rad,source\n1,0.0123,odom\n2,-3,imu_mag\n", "yaw.csv"));
  auto nan = parse_yaw_csv("t_ns,yaw_rad,source\n1,NaN,imu\n", "yaw.csv");
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().message, "yaw.csv line 2, field yaw_rad: 'NaN' is not a finite number");
  auto inf = parse_yaw_csv("t_ns,yaw_rad,source\n1,inf,imu\n", "yaw.csv");
  ASSERT_FALSE(inf);
  EXPECT_NE(inf.error().message.find("'inf' is not a finite number"), std::string::npos);
  auto source = parse_yaw_csv("t_ns,yaw_rad,source\n1,0,gyro\n", "yaw.csv");
  ASSERT_FALSE(source);
  EXPECT_EQ(source.error().message, "yaw.csv line 2, field source: 'gyro' is not one of imu, imu_mag, odom, fused");
  auto repeated = parse_yaw_csv("t_ns,yaw_rad,source\n1,0,imu\n1,0,imu\n", "yaw.csv");
  ASSERT_FALSE(repeated);
  EXPECT_EQ(repeated.error().code, ErrorCode::kOutOfOrder);
  EXPECT_NE(repeated.error().message.find("yaw.csv line 3, field t_ns"), std::string::npos);
}

TEST(OdomCsv, MissingColumnIsNamed) {
  auto rows = parse_odom_csv("t_ns,x,y,yaw,vx\n1,0,0,0,0\n", "odom.csv");
  ASSERT_FALSE(rows);
  EXPECT_NE(rows.error().message.find("odom.csv line 1: missing column 'wz'"), std::string::npos);
}

TEST(PoseCsv, RejectsCoordinatesBeyondTheLimit) {
  auto rows = parse_pose_csv("t_ns,x,y,z,yaw\n1,0,2e7,0,0\n", "truth.csv");
  ASSERT_FALSE(rows);
  EXPECT_NE(rows.error().message.find("truth.csv line 2, field y: "), std::string::npos);
}

TEST(PositionsCsv, ParsesLedIdListsAndRejectsBadOnes) {
  auto rows = parse_positions_csv(
      "t_ns,x,y,z,yaw,source,led_ids\n1033000000,1.2031,0.8820,0.2011,0.0131,vlp,3\n"
      "1033000000,1,1,0,0,fused,3;7;12\n1034000000,1,1,0,0,odom,\n",
      "positions.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 3u);
  EXPECT_EQ((*rows)[0].led_ids, (std::vector<std::uint32_t>{3}));
  EXPECT_EQ((*rows)[1].led_ids, (std::vector<std::uint32_t>{3, 7, 12}));
  EXPECT_EQ((*rows)[1].source, PositionSource::kFused);
  EXPECT_TRUE((*rows)[2].led_ids.empty());
  for (const char* ids : {"3;", ";3", "3;x", "-1", "4294967296"}) {
    auto bad = parse_positions_csv(std::string("t_ns,x,y,z,yaw,source,led_ids\n1,0,0,0,0,vlp,") + ids + "\n", "p.csv");
    ASSERT_FALSE(bad) << ids;
    EXPECT_NE(bad.error().message.find("p.csv line 2, field led_ids: "), std::string::npos);
  }
}

TEST(DetectionsCsv, EmptyLedIdMeansUnmatched) {
  auto rows = parse_detections_csv(
      "t_ns,image,led_id,frequency_hz,u,v,diameter_px\n1,images/0.png,,1565.4,100.5,200.25,30\n"
      "1,images/0.png,4,2000,10,20,31\n",
      "detections.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  EXPECT_FALSE((*rows)[0].led_id.has_value());
  EXPECT_EQ((*rows)[1].led_id, 4u);
  auto negative = parse_detections_csv("t_ns,image,led_id,frequency_hz,u,v,diameter_px\n1,a.png,,1,2,3,-4\n", "d.csv");
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().message.find("d.csv line 2, field diameter_px: -4 is negative"), std::string::npos);
}

TEST(CsvRoundTrip, EveryFileTypeReadsBackWhatWasWritten) {
  TempDir dir;
  const std::vector<FrameRow> frames = {{1000, "images/000000.png", 0, 0}, {1000, "images/a,b.png", 12, 34},
                                        {2000, "images/000002.png", 2047, 1535}};
  ASSERT_TRUE(write_frames_csv(dir.path() / "frames.csv", frames));
  auto frames_back = read_frames_csv(dir.path() / "frames.csv");
  ASSERT_TRUE(frames_back) << frames_back.error().message;
  ASSERT_EQ(frames_back->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ((*frames_back)[i].t_ns, frames[i].t_ns);
    EXPECT_EQ((*frames_back)[i].image, frames[i].image);
    EXPECT_EQ((*frames_back)[i].roi_x, frames[i].roi_x);
    EXPECT_EQ((*frames_back)[i].roi_y, frames[i].roi_y);
  }

  const std::vector<YawRow> yaw = {{1, 0.123456789, YawSource::kImu}, {2, -3.14159265, YawSource::kImuMag},
                                   {3, 1e-12, YawSource::kOdom}, {4, 7.5, YawSource::kFused}};
  ASSERT_TRUE(write_yaw_csv(dir.path() / "yaw.csv", yaw));
  auto yaw_back = read_yaw_csv(dir.path() / "yaw.csv");
  ASSERT_TRUE(yaw_back) << yaw_back.error().message;
  ASSERT_EQ(yaw_back->size(), yaw.size());
  for (std::size_t i = 0; i < yaw.size(); ++i) {
    EXPECT_EQ((*yaw_back)[i].t_ns, yaw[i].t_ns);
    EXPECT_NEAR((*yaw_back)[i].yaw_rad, yaw[i].yaw_rad, 1e-8 * std::abs(yaw[i].yaw_rad));
    EXPECT_EQ((*yaw_back)[i].source, yaw[i].source);
  }

  const std::vector<OdomRow> odom = {{10, 1.234567, -2.5, 0.3, 0.5, -0.25}, {20, 1.3, -2.4, 0.31, 0.5, -0.2}};
  ASSERT_TRUE(write_odom_csv(dir.path() / "odom.csv", odom));
  auto odom_back = read_odom_csv(dir.path() / "odom.csv");
  ASSERT_TRUE(odom_back) << odom_back.error().message;
  ASSERT_EQ(odom_back->size(), 2u);
  EXPECT_NEAR((*odom_back)[0].x_m, 1.234567, 1e-6);
  EXPECT_NEAR((*odom_back)[0].y_m, -2.5, 1e-6);
  EXPECT_NEAR((*odom_back)[0].yaw_rad, 0.3, 1e-9);
  EXPECT_NEAR((*odom_back)[0].vx_mps, 0.5, 1e-6);
  EXPECT_NEAR((*odom_back)[0].wz_radps, -0.25, 1e-9);

  const std::vector<PoseRow> truth = {{5, 1.2, 1.35, 0.2, 0.01}, {6, 1.25, 1.36, 0.2, 0.02}};
  ASSERT_TRUE(write_pose_csv(dir.path() / "truth.csv", truth));
  auto truth_back = read_pose_csv(dir.path() / "truth.csv");
  ASSERT_TRUE(truth_back) << truth_back.error().message;
  ASSERT_EQ(truth_back->size(), 2u);
  EXPECT_NEAR((*truth_back)[1].x_m, 1.25, 1e-6);
  EXPECT_NEAR((*truth_back)[1].z_m, 0.2, 1e-6);
  EXPECT_NEAR((*truth_back)[1].yaw_rad, 0.02, 1e-10);

  const std::vector<PositionRow> positions = {{7, 1.2031, 0.882, 0.2011, 0.0131, PositionSource::kVlp, {3}},
                                              {8, 1.21, 0.89, 0.2, 0.02, PositionSource::kOdom, {}},
                                              {8, 1.21, 0.89, 0.2, 0.02, PositionSource::kFused, {1, 2, 4000000000u}}};
  ASSERT_TRUE(write_positions_csv(dir.path() / "positions.csv", positions));
  auto positions_back = read_positions_csv(dir.path() / "positions.csv");
  ASSERT_TRUE(positions_back) << positions_back.error().message;
  ASSERT_EQ(positions_back->size(), 3u);
  EXPECT_EQ((*positions_back)[0].led_ids, positions[0].led_ids);
  EXPECT_EQ((*positions_back)[1].led_ids, positions[1].led_ids);
  EXPECT_EQ((*positions_back)[2].led_ids, positions[2].led_ids);
  EXPECT_EQ((*positions_back)[1].source, PositionSource::kOdom);
  EXPECT_NEAR((*positions_back)[0].x_m, 1.2031, 1e-6);

  const std::vector<DetectionRow> detections = {{7, "images/000000.png", 3, 1565.4, 1023.25, 767.5, 41.125},
                                                {7, "images/000000.png", std::nullopt, 0.0, 5, 6, 7}};
  ASSERT_TRUE(write_detections_csv(dir.path() / "detections.csv", detections));
  auto detections_back = read_detections_csv(dir.path() / "detections.csv");
  ASSERT_TRUE(detections_back) << detections_back.error().message;
  ASSERT_EQ(detections_back->size(), 2u);
  EXPECT_EQ((*detections_back)[0].led_id, 3u);
  EXPECT_FALSE((*detections_back)[1].led_id);
  EXPECT_DOUBLE_EQ((*detections_back)[0].frequency_hz, 1565.4);
  EXPECT_DOUBLE_EQ((*detections_back)[0].u_px, 1023.25);
  EXPECT_DOUBLE_EQ((*detections_back)[0].diameter_px, 41.125);
}

TEST(CsvRowWriter, RefusesRowsAReaderWouldReject) {
  TempDir dir;
  auto yaw = YawCsvWriter::create(dir.path() / "yaw.csv");
  ASSERT_TRUE(yaw);
  ASSERT_TRUE(yaw->append({10, 0.0, YawSource::kImu}));
  const Status nan = yaw->append({11, std::nan(""), YawSource::kImu});
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("yaw.csv line 3, field yaw_rad: nan is not a finite number"), std::string::npos)
      << nan.error().message;
  const Status back = yaw->append({9, 0.0, YawSource::kImu});
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, ErrorCode::kOutOfOrder);
  ASSERT_TRUE(yaw->close());
  auto read = read_yaw_csv(dir.path() / "yaw.csv");
  ASSERT_TRUE(read);
  EXPECT_EQ(read->size(), 1u);

  auto frames = FramesCsvWriter::create(dir.path() / "frames.csv");
  ASSERT_TRUE(frames);
  EXPECT_FALSE(frames->append({1, "../escape.png", 0, 0}));
  EXPECT_FALSE(frames->append({1, "a.png", -3, 0}));
}

TEST(CsvNumbers, AreWrittenWithoutLocale) {
  // Formatting goes through std::to_chars, which ignores the C locale; a
  // decimal comma would break every reader.
  std::string out;
  append_fixed(out, 1.5, kMetreDecimals);
  out += ' ';
  append_general(out, 0.0123, kAngleDigits);
  EXPECT_EQ(out, "1.500000 0.0123");
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(CsvRowWriter, WritesEachColumnWithTheFormatsPrecision) {
  // The exact bytes outside tools will read: metres to the micrometre,
  // angles to 9 significant digits, pixels to 1e-4, quoted text only where
  // needed, led id lists ';'-separated and empty fields for no value.
  TempDir dir;
  PositionRow position;
  position.t_ns = 1033000000;
  position.x_m = 1.2031;
  position.y_m = -0.5;
  position.z_m = 0.0;
  position.yaw_rad = 0.0131;
  position.source = PositionSource::kVlp;
  position.led_ids = {3, 12};
  PositionRow odom = position;
  odom.t_ns += 1;
  odom.source = PositionSource::kOdom;
  odom.led_ids.clear();
  const std::vector<PositionRow> positions = {position, odom};
  ASSERT_TRUE(write_positions_csv(dir.path() / "positions.csv", positions));
  EXPECT_EQ(file_text(dir.path() / "positions.csv"),
            "t_ns,x,y,z,yaw,source,led_ids\n"
            "1033000000,1.203100,-0.500000,0.000000,0.0131,vlp,3;12\n"
            "1033000001,1.203100,-0.500000,0.000000,0.0131,odom,\n");

  DetectionRow detection;
  detection.t_ns = 5;
  detection.image = "images/a,b.png";
  detection.frequency_hz = 4919.8123456;
  detection.u_px = 1023.12345;
  detection.v_px = 7.0;
  detection.diameter_px = 88.5;
  DetectionRow unmatched = detection;
  detection.led_id = 7;
  const std::vector<DetectionRow> detections = {detection, unmatched};
  ASSERT_TRUE(write_detections_csv(dir.path() / "detections.csv", detections));
  EXPECT_EQ(file_text(dir.path() / "detections.csv"),
            "t_ns,image,led_id,frequency_hz,u,v,diameter_px\n"
            "5,\"images/a,b.png\",7,4919.81235,1023.1235,7.0000,88.5000\n"
            "5,\"images/a,b.png\",,4919.81235,1023.1235,7.0000,88.5000\n");
}

TEST(CsvFiles, ReadErrorsNameThePath) {
  TempDir dir;
  auto missing = read_yaw_csv(dir.path() / "yaw.csv");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  test::write_text(dir.path() / "yaw.csv", "t_ns,yaw_rad,source\n1,x,imu\n");
  auto bad = read_yaw_csv(dir.path() / "yaw.csv");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, (dir.path() / "yaw.csv").string() + " line 2, field yaw_rad: 'x' is not a finite number");
}

}  // namespace
}  // namespace vlp
