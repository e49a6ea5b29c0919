// A survey streamed to the server over loopback, end to end with the real
// binaries: vlp-server on port 0 with a temporary data folder, the
// simulator's 8-LED survey (half resolution, stored crops) streamed through
// the SDK by `vlp-admin replay --survey`, `vlp-admin survey status`, and
// `survey finish --upload -o`, whose map is compared with the simulator's
// reference; a positioning replay then positions with the new map version.
// Bad input (SlamPose with NaN, poses going backwards, across a reconnect,
// SlamPose outside a survey, a second robot, finishing what is not there or
// has too few poses) goes over the raw protocol and vlp-admin. Bounds, not
// exact values: the images carry sensor noise.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "calibration/map_comparison.h"
#include "evaluation/truth_track.h"
#include "proto/conversions.h"
#include "proto/framing.h"
#include "recording/map_file.h"
#include "recording/recording_csv.h"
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

constexpr const char* kToken = "survey-test-bootstrap-admin";

class SurveyStreamTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new TempDir("vlp-survey-stream-");
    sim::ScenarioOptions so;  // the standard 8-LED survey (1200 frames) at half resolution
    so.width_px = 1024;
    so.height_px = 768;
    auto spec = sim::make_scenario("survey", so);
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto simulation = sim::Simulation::create(*spec, sim::SimulationOptions{});
    ASSERT_TRUE(simulation.ok()) << simulation.error().message;
    sim::OutputOptions out;
    out.crops = true;  // what a robot's SDK sends: crops around the lights
    out.threads = 2;
    auto written = sim::write_recording(*simulation, survey_dir(), out);
    ASSERT_TRUE(written.ok()) << written.error().message;
    RecordingReadOptions read;
    read.require_map = false;
    auto rec = read_recording(survey_dir(), read);
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    recording_ = new Recording(std::move(*rec));
  }
  static void TearDownTestSuite() {
    delete recording_;
    delete root_;
  }
  static fs::path survey_dir() { return root_->path() / "survey"; }
  static std::size_t distinct_frames() {
    std::size_t n = 0;
    for (std::size_t i = 0; i < recording_->frames.size(); ++i) {
      n += i == 0 || recording_->frames[i].t_ns != recording_->frames[i - 1].t_ns;
    }
    return n;
  }

  AdminRun run(const ServerProcess& server, std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server.address(), "--token", server.admin_credential(), "--timeout-s", "120"});
    return admin(scratch_.path(), std::move(args), {"VLP_PLAIN=1"});  // the RawRobots speak plain TCP
  }

  // A credential of `role` for `building`, made once per server with its
  // bootstrap token, as an operator would.
  std::string credential(ServerProcess& server, const std::string& role, const std::string& building) {
    std::string& token = credentials_[role + "/" + building];
    if (token.empty()) token = server.make_credential(role, building, role + "-" + building);
    EXPECT_FALSE(token.empty()) << server.last_make().err;
    return token;
  }

  v1::Hello hello(const std::string& robot, const std::string& building, v1::SessionMode mode) {
    v1::Hello h;
    h.set_protocol_version(proto::kProtocolVersion);
    h.set_robot_id(robot);
    h.set_building(building);
    *h.mutable_camera() = proto::ToProto(recording_->meta.camera);
    *h.mutable_mount() = proto::ToProto(recording_->meta.mount);
    h.set_mode(mode);
    h.set_credentials(hello_credentials_);
    return h;
  }

  // A raw robot past its Hello (survey or positioning), or a failure.
  std::unique_ptr<RawRobot> connect(int port, const std::string& robot, const std::string& building,
                                    v1::SessionMode mode) {
    auto r = std::make_unique<RawRobot>(port);
    EXPECT_TRUE(r->send(MessageType::kHello, hello(robot, building, mode)));
    auto welcome = r->next<v1::HelloReply>(MessageType::kHelloReply);
    EXPECT_TRUE(welcome.has_value());
    EXPECT_EQ(welcome ? welcome->result() : v1::RESULT_CODE_UNSPECIFIED, v1::RESULT_CODE_OK)
        << (welcome ? welcome->message() : "no HelloReply");
    return r;
  }

  static v1::SlamPose pose(std::int64_t t_ns, double x_m) {
    v1::SlamPose p;
    p.set_t_ns(t_ns);
    p.set_x_m(x_m);
    return p;
  }

  TempDir scratch_{"vlp-survey-stream-run-"};
  std::map<std::string, std::string> credentials_;
  std::string hello_credentials_;  // what hello() presents
  static inline TempDir* root_ = nullptr;
  static inline Recording* recording_ = nullptr;
};

TEST_F(SurveyStreamTest, StreamedSurveyBecomesTheMapThatPositioningUses) {
  ServerProcess server(scratch_.path(), kToken, plain_tcp());
  ASSERT_GT(server.port(), 0);
  const std::string building = recording_->meta.building;

  const AdminRun before = run(server, {"survey", "status", building});
  EXPECT_EQ(before.code, 4) << before.err;
  EXPECT_NE(before.err.find("no survey of building '" + building + "'"), std::string::npos) << before.err;

  const AdminRun streamed = run(server, {"replay", survey_dir().string(), "--survey", "--fast", "--credentials",
                                                credential(server, "surveyor", building)});
  ASSERT_EQ(streamed.code, 0) << streamed.err;
  const std::size_t frames = distinct_frames();
  EXPECT_NE(streamed.out.find("streamed " + std::to_string(frames) + " frames and " +
                              std::to_string(recording_->slam.size()) + " SLAM poses"),
            std::string::npos)
      << streamed.out;
  EXPECT_NE(streamed.out.find(std::to_string(frames) + " frames added"), std::string::npos) << streamed.out;

  const AdminRun status = run(server, {"survey", "status", building});
  ASSERT_EQ(status.code, 0) << status.err;
  EXPECT_EQ(table_value(status.out, "frames"), std::to_string(frames)) << status.out;
  EXPECT_EQ(table_value(status.out, "SLAM poses"), std::to_string(recording_->slam.size())) << status.out;
  EXPECT_EQ(table_value(status.out, "LEDs found so far"), "8") << status.out;
  EXPECT_GT(std::stoul(table_value(status.out, "modulated detections")), 500u) << status.out;
  const double driven_m = std::stod(table_value(status.out, "distance driven (m)"));
  EXPECT_GT(driven_m, 17.0) << status.out;  // the lawn-mower drive is about 18.8 m
  EXPECT_LT(driven_m, 20.5) << status.out;
  EXPECT_NE(status.out.find("(not connected)"), std::string::npos) << "the replay's session has ended";

  const fs::path map_path = scratch_.path() / "surveyed.json";
  const AdminRun finished =
      run(server, {"survey", "finish", building, "--led-diameter-m", "0.15", "--upload", "-o", map_path.string()});
  ASSERT_EQ(finished.code, 0) << finished.err;
  EXPECT_NE(finished.out.find("uploaded map of '" + building + "': version 1, 8 LEDs"), std::string::npos)
      << finished.out;
  EXPECT_NE(finished.out.find("inter-LED"), std::string::npos) << "the calibrate report:\n" << finished.out;

  auto surveyed = read_map_file(map_path);
  ASSERT_TRUE(surveyed.ok()) << surveyed.error().message;
  auto reference = read_map_file(survey_dir() / "reference-map.json", MapValidationOptions{0.0, 0.0});
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  auto c = calibration::compare_maps(*surveyed, *reference);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->matches.size(), 8u);
  EXPECT_TRUE(c->unmatched_survey_ids.empty()) << "invented an LED";
  EXPECT_TRUE(c->unmatched_reference_ids.empty()) << "missed an LED";
  EXPECT_LE(c->frequency_error_hz.max_abs, 5.0);
  EXPECT_LT(c->distance_error_m.max_abs, 0.03);
  EXPECT_LT(c->distance_error_m.mean_abs, 0.015);

  const AdminRun list = run(server, {"map", "list"});
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_NE(list.out.find(building), std::string::npos) << list.out;
  const AdminRun gone = run(server, {"survey", "status", building});
  EXPECT_EQ(gone.code, 4) << "an uploaded survey has ended";

  // A positioning session of the building now positions with version 1.
  const fs::path out_dir = scratch_.path() / "positioning";
  const AdminRun positioned = run(server, {"replay", survey_dir().string(), "--fast", "-o", out_dir.string(), "--credentials",
                                                  credential(server, "robot", building)});
  ASSERT_EQ(positioned.code, 0) << positioned.err;
  auto positions = read_positions_csv(out_dir / "positions.csv");
  ASSERT_TRUE(positions.ok()) << positions.error().message;
  EXPECT_GT(positions->size(), frames / 3) << positioned.out;
  evaluation::TruthTrack truth(recording_->truth);
  std::vector<double> errors_m;
  for (const PositionRow& p : *positions) {
    if (auto t = truth.at(p.t_ns)) errors_m.push_back(std::hypot(p.x_m - t->x_m, p.y_m - t->y_m));
  }
  ASSERT_FALSE(errors_m.empty());
  std::nth_element(errors_m.begin(), errors_m.begin() + errors_m.size() / 2, errors_m.end());
  EXPECT_LT(errors_m[errors_m.size() / 2], 0.05) << "median position error with the surveyed map";
}

TEST_F(SurveyStreamTest, DiscardEndsTheSurveyAndAnyRobotMayStartANewOne) {
  ServerProcess server(scratch_.path(), kToken, plain_tcp());
  ASSERT_GT(server.port(), 0);
  hello_credentials_ = credential(server, "surveyor", "lab");
  auto first = connect(server.port(), "raw", "lab", v1::SESSION_MODE_SURVEY);
  ASSERT_TRUE(first->send(MessageType::kSlamPose, pose(1'000'000'000, 0.0)));
  ASSERT_TRUE(first->send(MessageType::kSlamPose, pose(2'000'000'000, 1.0)));
  std::string poses;
  for (int i = 0; i < 100 && poses != "2"; ++i) {
    poses = table_value(run(server, {"survey", "status", "lab"}).out, "SLAM poses");
    if (poses != "2") ::usleep(50'000);
  }
  ASSERT_EQ(poses, "2");

  const AdminRun discarded = run(server, {"survey", "discard", "lab"});
  ASSERT_EQ(discarded.code, 0) << discarded.err;
  EXPECT_NE(discarded.out.find("discarded the survey of 'lab' fed by robot 'raw': 0 frames, 0 detections, 2 SLAM poses"),
            std::string::npos)
      << discarded.out;
  EXPECT_NE(discarded.err.find("robot 'raw' was still connected"), std::string::npos) << discarded.err;
  const AdminRun gone = run(server, {"survey", "status", "lab"});
  EXPECT_EQ(gone.code, 4) << gone.out;
  const AdminRun again = run(server, {"survey", "discard", "lab"});
  EXPECT_EQ(again.code, 4);
  EXPECT_NE(again.err.find("no survey of building 'lab'"), std::string::npos) << again.err;

  // The robot that fed it is told, and its session goes on.
  ASSERT_TRUE(first->send(MessageType::kSlamPose, pose(3'000'000'000, 2.0)));
  auto e = first->next<v1::Error>(MessageType::kError);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_FALSE(e->fatal());
  EXPECT_NE(e->message().find("discarded by an operator"), std::string::npos) << e->message();

  // Another robot (refused while the first one's survey ran) starts afresh.
  auto second = connect(server.port(), "other", "lab", v1::SESSION_MODE_SURVEY);
  ASSERT_TRUE(second->send(MessageType::kSlamPose, pose(500'000'000, 0.0)));  // earlier than the old track: new survey
  std::string robot_line;
  for (int i = 0; i < 100; ++i) {
    const AdminRun status = run(server, {"survey", "status", "lab"});
    if (status.code == 0 && table_value(status.out, "SLAM poses") == "1") {
      robot_line = status.out;
      break;
    }
    ::usleep(50'000);
  }
  EXPECT_NE(robot_line.find("fed by robot 'other' (connected)"), std::string::npos) << robot_line;
}

TEST_F(SurveyStreamTest, BadInputIsRefusedWithClearMessages) {
  ServerProcess server(scratch_.path(), kToken, plain_tcp());
  ASSERT_GT(server.port(), 0);
  hello_credentials_ = credential(server, "surveyor", "lab");
  {
    auto connected = connect(server.port(), "raw", "lab", v1::SESSION_MODE_SURVEY);  // a survey needs no map
    RawRobot& robot = *connected;

    v1::SlamPose nan = pose(1'000'000'000, std::nan(""));
    ASSERT_TRUE(robot.send(MessageType::kSlamPose, nan));
    auto e = robot.next<v1::Error>(MessageType::kError);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code(), v1::RESULT_CODE_INVALID_VALUE);
    EXPECT_FALSE(e->fatal());
    EXPECT_NE(e->message().find("x_m"), std::string::npos) << e->message();

    ASSERT_TRUE(robot.send(MessageType::kSlamPose, pose(2'000'000'000, 0.0)));
    ASSERT_TRUE(robot.send(MessageType::kSlamPose, pose(1'000'000'000, 0.0)));
    e = robot.next<v1::Error>(MessageType::kError);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code(), v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER) << e->message();
    EXPECT_NE(e->message().find("1000000000"), std::string::npos) << e->message();
  }
  // The pose at 2 s was added before the refusal was sent: one pose is too few.
  const AdminRun few = run(server, {"survey", "finish", "lab", "--led-diameter-m", "0.15"});
  EXPECT_EQ(few.code, 4);
  EXPECT_NE(few.err.find("has 1 SLAM pose; at least 2"), std::string::npos) << few.err;

  const AdminRun none = run(server, {"survey", "finish", "nowhere", "--led-diameter-m", "0.15", "--upload"});
  EXPECT_EQ(none.code, 4);
  EXPECT_NE(none.err.find("no survey of building 'nowhere'"), std::string::npos) << none.err;
  const AdminRun unplaced = run(server, {"survey", "finish", "lab"});
  EXPECT_EQ(unplaced.code, 2);
  EXPECT_NE(unplaced.err.find("exactly one of --ceiling-height-m and --led-diameter-m"), std::string::npos)
      << unplaced.err;

  {
    // The robot reconnects: its survey (and the order of its poses) is still there.
    auto reconnected = connect(server.port(), "raw", "lab", v1::SESSION_MODE_SURVEY);
    RawRobot& again = *reconnected;
    ASSERT_TRUE(again.send(MessageType::kSlamPose, pose(1'500'000'000, 0.0)));
    auto e = again.next<v1::Error>(MessageType::kError);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code(), v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER) << e->message();
    ASSERT_TRUE(again.send(MessageType::kSlamPose, pose(3'000'000'000, 1.0)));

    RawRobot intruder(server.port());
    ASSERT_TRUE(intruder.send(MessageType::kHello, hello("other", "lab", v1::SESSION_MODE_SURVEY)));
    auto refused = intruder.next<v1::HelloReply>(MessageType::kHelloReply);
    ASSERT_TRUE(refused.has_value());
    EXPECT_NE(refused->result(), v1::RESULT_CODE_OK);
    EXPECT_NE(refused->message().find("robot 'raw'"), std::string::npos) << refused->message();

    // Poses are added in order on the pool; poll until the second shows.
    std::string poses;
    for (int i = 0; i < 100 && poses != "2"; ++i) {
      poses = table_value(run(server, {"survey", "status", "lab"}).out, "SLAM poses");
      if (poses != "2") ::usleep(50'000);
    }
    EXPECT_EQ(poses, "2");
  }

  // SlamPose in a positioning session is a named mistake, not silence.
  LedMap map{"mapped", {Led{1, 2000.0, Eigen::Vector3d(1.0, 1.0, 2.7), 0.15}}};
  const fs::path map_path = scratch_.path() / "mapped.json";
  ASSERT_TRUE(write_map_file(map_path, map).ok());
  ASSERT_EQ(run(server, {"map", "upload", map_path.string()}).code, 0);
  hello_credentials_ = credential(server, "robot", "mapped");
  auto connected = connect(server.port(), "pos", "mapped", v1::SESSION_MODE_POSITIONING);
  RawRobot& positioning = *connected;
  ASSERT_TRUE(positioning.send(MessageType::kSlamPose, pose(1'000'000'000, 0.0)));
  auto e = positioning.next<v1::Error>(MessageType::kError);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), v1::RESULT_CODE_INVALID_VALUE);
  EXPECT_NE(e->message().find("positioning session"), std::string::npos) << e->message();
}

}  // namespace
}  // namespace vlp
