// The fault test of surveys that last: a real vlp-server on a real SQLite
// file is killed with SIGKILL while a robot (the raw wire protocol, paced by
// the answers as the SDK's replay is) streams a simulated survey into it.
// After a restart on the same data folder the store passes PRAGMA
// integrity_check, the survey is back as of its last flush (`vlp-admin
// survey status` shows exactly the rows the checkpoint holds, none
// half-written), the robot reconnects and sends what the checkpoint lacks,
// and `survey finish --upload` solves the same map as `vlp-admin
// calibrate`'s code does offline from the whole recording: nothing was lost
// up to the last flush and nothing counted twice. An uploaded survey stays
// gone across a further restart.
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "calibration/recording_survey.h"
#include "proto/conversions.h"
#include "recording/map_file.h"
#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tests/admin/admin_processes.h"
#include "tests/system/raw_robot.h"
#include "vlp/v1/robot.pb.h"

namespace vlp {
namespace {

namespace fs = std::filesystem;
using admin::testing::admin;
using admin::testing::AdminRun;
using admin::testing::plain_tcp;
using admin::testing::ServerProcess;
using admin::testing::table_value;
using admin::testing::TempDir;
using proto::MessageType;
using vlp::testing::RawRobot;

constexpr const char* kToken = "survey-crash-bootstrap-admin";
constexpr const char* kRobot = "surveyor";
constexpr double kLedDiameterM = 0.15;
constexpr std::size_t kMaxUnanswered = 8;  // the server's max_frames_in_flight: none dropped

// The first integer a query returns (-1 when it cannot be read).
std::int64_t query_int(const fs::path& db_path, const char* sql) {
  sqlite3* db = nullptr;
  std::int64_t value = -1;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 2000);
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) == SQLITE_OK && sqlite3_step(stmt) == SQLITE_ROW) {
      value = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  return value;
}

std::string integrity_check(const fs::path& db_path) {
  sqlite3* db = nullptr;
  std::string result;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    sqlite3_exec(
        db, "PRAGMA integrity_check",
        [](void* out, int, char** values, char**) {
          *static_cast<std::string*>(out) += values[0] ? values[0] : "";
          return 0;
        },
        &result, nullptr);
  }
  sqlite3_close(db);
  return result;
}

// One input of the survey in the order a robot sends it: frames and SLAM
// poses merged by time.
struct Input {
  bool frame = false;
  std::size_t index = 0;  // into frames() or the recording's slam rows
  TimeNs t_ns = 0;
};

class SurveyCrashTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new TempDir("vlp-survey-crash-");
    sim::ScenarioOptions so;  // the 8-LED survey at half resolution, its first 15 s
    so.width_px = 1024;
    so.height_px = 768;
    so.size = 450;
    auto spec = sim::make_scenario("survey", so);
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto simulation = sim::Simulation::create(*spec, sim::SimulationOptions{});
    ASSERT_TRUE(simulation.ok()) << simulation.error().message;
    sim::OutputOptions out;
    out.crops = true;
    out.threads = 2;
    ASSERT_TRUE(sim::write_recording(*simulation, survey_dir(), out).ok());
    RecordingReadOptions read;
    read.require_map = false;
    auto rec = read_recording(survey_dir(), read);
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    recording_ = new Recording(std::move(*rec));
    frames_ = new std::vector<v1::Frame>;
    for (std::size_t i = 0; i < recording_->frames.size();) {
      v1::Frame f;
      f.set_frame_id(frames_->size() + 1);
      f.set_t_ns(recording_->frames[i].t_ns);
      f.set_sensor_width_px(static_cast<std::uint32_t>(recording_->meta.camera.width_px));
      f.set_sensor_height_px(static_cast<std::uint32_t>(recording_->meta.camera.height_px));
      for (; i < recording_->frames.size() && recording_->frames[i].t_ns == f.t_ns(); ++i) {
        const FrameRow& row = recording_->frames[i];
        auto image = load_frame_image(*recording_, row);
        ASSERT_TRUE(image.ok()) << image.error().message;
        v1::Crop* crop = f.add_crops();
        crop->set_roi_x(row.roi_x);
        crop->set_roi_y(row.roi_y);
        crop->set_width_px(static_cast<std::uint32_t>(image->width_px));
        crop->set_height_px(static_cast<std::uint32_t>(image->height_px));
        crop->set_encoding(v1::IMAGE_ENCODING_RAW_GRAY8);
        crop->set_data(image->pixels.data(), image->pixels.size());
      }
      frames_->push_back(std::move(f));
    }
    inputs_ = new std::vector<Input>;
    for (std::size_t i = 0; i < frames_->size(); ++i) inputs_->push_back({true, i, (*frames_)[i].t_ns()});
    for (std::size_t i = 0; i < recording_->slam.size(); ++i) inputs_->push_back({false, i, recording_->slam[i].t_ns});
    std::stable_sort(inputs_->begin(), inputs_->end(), [](const Input& a, const Input& b) { return a.t_ns < b.t_ns; });
  }
  static void TearDownTestSuite() {
    delete inputs_;
    delete frames_;
    delete recording_;
    delete root_;
  }
  static fs::path survey_dir() { return root_->path() / "survey"; }

  AdminRun run(const ServerProcess& server, std::vector<std::string> args) {
    args.insert(args.begin(),
                {"--server", server.address(), "--token", server.admin_credential(), "--timeout-s", "120"});
    return admin(scratch_.path(), std::move(args), {"VLP_PLAIN=1"});  // the RawRobots speak plain TCP
  }

  std::unique_ptr<RawRobot> connect(int port) {
    auto robot = std::make_unique<RawRobot>(port);
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id(kRobot);
    h.set_building(recording_->meta.building);
    h.set_credentials(credential_);
    *h.mutable_camera() = proto::ToProto(recording_->meta.camera);
    *h.mutable_mount() = proto::ToProto(recording_->meta.mount);
    h.set_mode(v1::SESSION_MODE_SURVEY);
    EXPECT_TRUE(robot->send(MessageType::kHello, h));
    auto welcome = robot->next<v1::HelloReply>(MessageType::kHelloReply);
    EXPECT_TRUE(welcome.has_value());
    EXPECT_EQ(welcome ? welcome->result() : v1::RESULT_CODE_UNSPECIFIED, v1::RESULT_CODE_OK)
        << (welcome ? welcome->message() : "no HelloReply");
    unanswered_ = 0;
    return robot;
  }

  // Reads one reply: a frame's answer, or an Error (which fails the test:
  // nothing this robot sends is wrong). False when nothing came.
  bool read_reply(RawRobot& robot) {
    auto r = robot.next_any();
    if (!r) return false;
    if (r->type == MessageType::kNoFix) {
      --unanswered_;
    } else if (r->type == MessageType::kError) {
      auto e = r->as<v1::Error>();
      ADD_FAILURE() << "the server refused input: " << (e ? e->message() : "?");
      if (e && e->frame_id() != 0) --unanswered_;
    }
    return true;
  }

  // Sends the inputs, skipping frames before first_frame and poses before
  // first_pose, never more than kMaxUnanswered frames ahead of the answers.
  void send(RawRobot& robot, std::size_t from, std::size_t to, std::size_t first_frame = 0,
            std::size_t first_pose = 0) {
    for (std::size_t k = from; k < to; ++k) {
      const Input& in = (*inputs_)[k];
      if (in.frame) {
        if (in.index < first_frame) continue;
        while (unanswered_ >= kMaxUnanswered) ASSERT_TRUE(read_reply(robot)) << "no answer from the server";
        ASSERT_TRUE(robot.send(MessageType::kFrame, (*frames_)[in.index]));
        ++unanswered_;
      } else {
        if (in.index < first_pose) continue;
        const PoseRow& p = recording_->slam[in.index];
        v1::SlamPose pose;
        pose.set_t_ns(p.t_ns);
        pose.set_x_m(p.x_m);
        pose.set_y_m(p.y_m);
        pose.set_z_m(p.z_m);
        pose.set_yaw_rad(p.yaw_rad);
        ASSERT_TRUE(robot.send(MessageType::kSlamPose, pose));
      }
    }
  }

  void drain(RawRobot& robot) {
    while (unanswered_ > 0) ASSERT_TRUE(read_reply(robot)) << unanswered_ << " frames unanswered";
  }

  static std::pair<std::size_t, std::size_t> counts_up_to(std::size_t inputs) {
    std::size_t frames = 0;
    for (std::size_t k = 0; k < inputs; ++k) frames += (*inputs_)[k].frame;
    return {frames, inputs - frames};
  }

  TempDir scratch_{"vlp-survey-crash-run-"};
  std::size_t unanswered_ = 0;
  std::string credential_;  // the robot's surveyor credential, made at the first start
  static inline TempDir* root_ = nullptr;
  static inline Recording* recording_ = nullptr;
  static inline std::vector<v1::Frame>* frames_ = nullptr;
  static inline std::vector<Input>* inputs_ = nullptr;
};

TEST_F(SurveyCrashTest, AKilledServerResumesTheSurveyFromItsLastFlush) {
  const fs::path data = scratch_.path() / "data";
  fs::create_directories(data);
  const fs::path db = data / "maps.db";
  const std::string building = recording_->meta.building;
  const std::size_t total = inputs_->size();
  const std::size_t half = total / 2;
  const std::size_t more = half + total / 5;
  std::size_t stored_frames = 0;
  std::size_t stored_poses = 0;
  {
    ServerProcess server(data, kToken, plain_tcp());
    ASSERT_GT(server.port(), 0);
    credential_ = server.make_credential("surveyor", building, "crash-surveyor");
    ASSERT_FALSE(credential_.empty()) << server.last_make().err;
    auto robot = connect(server.port());
    send(*robot, 0, half);
    drain(*robot);
    // Everything of the first half is in the checkpoint (a flush every 0.5 s).
    const auto [half_frames, half_poses] = counts_up_to(half);
    for (int i = 0; i < 300; ++i) {
      if (query_int(db, "SELECT count(*) FROM survey_frames") == static_cast<std::int64_t>(half_frames) &&
          query_int(db, "SELECT count(*) FROM survey_poses") == static_cast<std::int64_t>(half_poses))
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_EQ(query_int(db, "SELECT count(*) FROM survey_frames"), static_cast<std::int64_t>(half_frames));
    // More input, and the server dies in the middle of it: no shutdown, no last flush.
    send(*robot, half, more);
    server.kill_hard();
    EXPECT_EQ(integrity_check(db), "ok");
    stored_frames = static_cast<std::size_t>(query_int(db, "SELECT count(*) FROM survey_frames"));
    stored_poses = static_cast<std::size_t>(query_int(db, "SELECT count(*) FROM survey_poses"));
    const auto [sent_frames, sent_poses] = counts_up_to(more);
    EXPECT_GE(stored_frames, half_frames);
    EXPECT_LE(stored_frames, sent_frames);
    EXPECT_GE(stored_poses, half_poses);
    EXPECT_LE(stored_poses, sent_poses);
    EXPECT_EQ(query_int(db, "SELECT count(*) FROM survey_lights"),
              query_int(db, "SELECT coalesce(sum(lights), 0) FROM survey_frames"))
        << "every stored frame has all its lights";
    std::printf("killed with %zu of %zu frames and %zu of %zu poses sent; the checkpoint held %zu and %zu\n",
                sent_frames, frames_->size(), sent_poses, recording_->slam.size(), stored_frames, stored_poses);
  }

  fs::path map_path = scratch_.path() / "surveyed.json";
  {
    ServerProcess server(data, kToken, plain_tcp());
    ASSERT_GT(server.port(), 0);
    const AdminRun status = run(server, {"survey", "status", building});
    ASSERT_EQ(status.code, 0) << status.err;
    EXPECT_NE(status.out.find("fed by robot '" + std::string(kRobot) + "' (not connected)"), std::string::npos)
        << status.out;
    EXPECT_EQ(table_value(status.out, "frames"), std::to_string(stored_frames)) << status.out;
    EXPECT_EQ(table_value(status.out, "SLAM poses"), std::to_string(stored_poses)) << status.out;
    EXPECT_EQ(table_value(status.out, "resumed after a restart"), "yes") << status.out;

    // The robot is back (the same id and credential) and sends what the checkpoint lacks.
    auto robot = connect(server.port());
    send(*robot, 0, total, stored_frames, stored_poses);
    drain(*robot);
    std::string frames, poses;
    for (int i = 0; i < 200; ++i) {
      const AdminRun now = run(server, {"survey", "status", building});
      frames = table_value(now.out, "frames");
      poses = table_value(now.out, "SLAM poses");
      if (frames == std::to_string(frames_->size()) && poses == std::to_string(recording_->slam.size())) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_EQ(frames, std::to_string(frames_->size()));
    ASSERT_EQ(poses, std::to_string(recording_->slam.size()));

    const AdminRun finished = run(server, {"survey", "finish", building, "--led-diameter-m", "0.15", "--upload", "-o",
                                           map_path.string()});
    ASSERT_EQ(finished.code, 0) << finished.err << finished.out;
  }

  // The same map as the whole recording gives offline.
  auto offline = calibration::survey_from_recording(*recording_, calibration::RecordingSurveyOptions{});
  ASSERT_TRUE(offline.ok()) << offline.error().message;
  calibration::SurveyOptions options;
  options.building = building;
  options.led_diameter_m = kLedDiameterM;
  auto expected = offline->finish(options);
  ASSERT_TRUE(expected.ok()) << expected.error().message;
  auto surveyed = read_map_file(map_path);
  ASSERT_TRUE(surveyed.ok()) << surveyed.error().message;
  ASSERT_EQ(surveyed->leds.size(), expected->map.leds.size());
  ASSERT_GE(surveyed->leds.size(), 1u);
  for (std::size_t i = 0; i < surveyed->leds.size(); ++i) {
    const Led& a = surveyed->leds[i];
    const Led& b = expected->map.leds[i];
    EXPECT_NEAR(a.frequency_hz, b.frequency_hz, 1e-3) << "LED " << a.id;
    EXPECT_NEAR((a.position_m - b.position_m).norm(), 0.0, 1e-6) << "LED " << a.id;
  }

  // Uploaded: its checkpoint went with it, also across a restart.
  EXPECT_EQ(query_int(db, "SELECT count(*) FROM surveys"), 0);
  ServerProcess again(data, kToken, plain_tcp());
  ASSERT_GT(again.port(), 0);
  EXPECT_EQ(run(again, {"survey", "status", building}).code, 4);
}

}  // namespace
}  // namespace vlp
