// vlp-admin in process: argument handling, what each command sends, how it
// prints replies, and its exit codes. A fake stands in for the server.
#include "admin/cli.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "admin/exit_codes.h"
#include "recording/map_file.h"

namespace vlp::admin {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kData = VLP_TEST_DATA_DIR;

// Records requests and answers each with the next canned result.
struct FakeServer {
  std::vector<v1::AdminRequest> requests;
  std::function<CallResult(const v1::AdminRequest&)> answer = [](const v1::AdminRequest& r) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_request_id(r.request_id());
    ok.reply.set_result(v1::RESULT_CODE_OK);
    return ok;
  };

  std::function<CallResult(const v1::AdminRequest&)> sender() {
    return [this](const v1::AdminRequest& r) {
      requests.push_back(r);
      return answer(r);
    };
  }
};

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

CliRun run(std::vector<std::string> args, FakeServer* server = nullptr) {
  args.insert(args.begin(), "vlp-admin");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  CliRun r;
  r.code = run_cli(static_cast<int>(argv.size()), argv.data(), out, err,
                   server ? server->sender() : std::function<CallResult(const v1::AdminRequest&)>{});
  r.out = out.str();
  r.err = err.str();
  return r;
}

CallResult refused(v1::ResultCode code, const std::string& message) {
  CallResult r;
  r.ok = true;
  r.reply.set_result(code);
  r.reply.set_message(message);
  return r;
}

TEST(Cli, NoCommandIsUsage) {
  CliRun r = run({});
  EXPECT_EQ(r.code, kExitUsage);
}

TEST(Cli, HelpIsOk) {
  CliRun r = run({"--help"});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("plan-frequencies"));
  EXPECT_THAT(r.out, HasSubstr("Exit codes"));
}

TEST(Cli, UnknownCommandAndMissingArgumentsAreUsage) {
  EXPECT_EQ(run({"frobnicate"}).code, kExitUsage);
  EXPECT_EQ(run({"map"}).code, kExitUsage);
  EXPECT_EQ(run({"map", "upload"}).code, kExitUsage);
  EXPECT_EQ(run({"--timeout-s", "0", "map", "list"}).code, kExitUsage);
  EXPECT_EQ(run({"--timeout-s", "abc", "map", "list"}).code, kExitUsage);
}

TEST(Cli, BadServerAddressIsUsage) {
  CliRun r = run({"--server", "no-port", "map", "list"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("'no-port'"));
}

TEST(MapUpload, SendsTheFilesMapWithTheToken) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest& r) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    ok.reply.mutable_map_summary()->set_building(r.map_put().map().building());
    ok.reply.mutable_map_summary()->set_version(4);
    ok.reply.mutable_map_summary()->set_led_count(static_cast<std::uint32_t>(r.map_put().map().leds_size()));
    return ok;
  };
  CliRun r = run({"--token", "s3cret", "map", "upload", kData + "/lab-a.json"}, &server);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.out, "uploaded map of 'lab-a': version 4, 3 LEDs\n");
  ASSERT_EQ(server.requests.size(), 1u);
  const v1::AdminRequest& sent = server.requests[0];
  ASSERT_TRUE(sent.has_map_put());
  EXPECT_EQ(sent.map_put().map().building(), "lab-a");
  ASSERT_EQ(sent.map_put().map().leds_size(), 3);
  EXPECT_EQ(sent.map_put().map().leds(2).id(), 3u);
  EXPECT_EQ(sent.map_put().map().leds(2).frequency_hz(), 3333.3);
  EXPECT_EQ(sent.map_put().map().leds(2).z_m(), 2.75);
}

TEST(MapUpload, BadFilesNeverReachTheServer) {
  for (const char* file : {"duplicate-ids.json", "missing-field.json", "does-not-exist.json"}) {
    FakeServer server;
    CliRun r = run({"map", "upload", kData + "/" + file}, &server);
    EXPECT_EQ(r.code, kExitBadFile) << file;
    EXPECT_THAT(r.err, HasSubstr(file));
    EXPECT_TRUE(server.requests.empty()) << file;
  }
}

TEST(MapUpload, ServerRefusalIsExitFourWithItsCode) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) { return refused(v1::RESULT_CODE_INVALID_MAP, "LED 2 clashes"); };
  CliRun r = run({"map", "upload", kData + "/lab-a.json"}, &server);
  EXPECT_EQ(r.code, kExitRefused);
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_INVALID_MAP: LED 2 clashes"));
}

TEST(MapUpload, PermissionDeniedWithoutTokenHints) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) { return refused(v1::RESULT_CODE_PERMISSION_DENIED, "no"); };
  CliRun r = run({"map", "list"}, &server);
  EXPECT_EQ(r.code, kExitRefused);
  EXPECT_THAT(r.err, HasSubstr("VLP_ADMIN_TOKEN"));
}

TEST(Credentials, MakeSendsTheRoleAndPrintsOnlyTheTokenOnStdout) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest& r) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    v1::CredentialMade* made = ok.reply.mutable_credential_made();
    made->set_token("vlp1.0123456789abcdef.secret");
    made->mutable_credential()->set_name(r.credential_make().name());
    made->mutable_credential()->set_role(r.credential_make().role());
    made->mutable_credential()->set_building(r.credential_make().building());
    made->mutable_credential()->set_key_id("0123456789abcdef");
    return ok;
  };
  CliRun r = run({"credentials", "make", "--role", "robot", "--building", "lab-a", "--name", "lab-a-robots"}, &server);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.out, "vlp1.0123456789abcdef.secret\n");
  EXPECT_THAT(r.err, HasSubstr("made credential 'lab-a-robots' (robot of 'lab-a', key id 0123456789abcdef)"));
  ASSERT_EQ(server.requests.size(), 1u);
  EXPECT_EQ(server.requests[0].credential_make().role(), "robot");
  EXPECT_EQ(server.requests[0].credential_make().building(), "lab-a");
}

TEST(Credentials, BadRolesAndScopesAreUsageErrorsAndNeverSent) {
  FakeServer server;
  CliRun r = run({"credentials", "make", "--role", "root", "--name", "x"}, &server);
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("map-writer"));
  r = run({"credentials", "make", "--role", "surveyor", "--name", "x"}, &server);
  EXPECT_EQ(r.code, kExitUsage);
  r = run({"credentials", "make", "--role", "server-admin", "--building", "lab-a", "--name", "x"}, &server);
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_TRUE(server.requests.empty());
}

TEST(Credentials, AuthenticationFailedWithoutTokenHints) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) { return refused(v1::RESULT_CODE_AUTHENTICATION_FAILED, "no"); };
  CliRun r = run({"credentials", "list"}, &server);
  EXPECT_EQ(r.code, kExitRefused);
  EXPECT_THAT(r.err, HasSubstr("VLP_ADMIN_TOKEN"));
}

TEST(Transport, FailuresAreExitThree) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) {
    CallResult r;
    r.error = CallError{TransportFailure::kTimeout, "no reply from 10.0.0.1:7700 within the timeout"};
    return r;
  };
  CliRun r = run({"stats"}, &server);
  EXPECT_EQ(r.code, kExitConnection);
  EXPECT_THAT(r.err, HasSubstr("timed out: no reply from 10.0.0.1:7700"));
}

v1::LedMap wire_map() {
  v1::LedMap map;
  map.set_building("lab-a");
  map.set_version(7);
  v1::Led* led = map.add_leds();
  led->set_id(9);
  led->set_frequency_hz(2000.0);
  led->set_x_m(1.0);
  led->set_y_m(2.0);
  led->set_z_m(3.0);
  led->set_diameter_m(0.1);
  return map;
}

TEST(MapDownload, WritesTheMapFileThatReadsBack) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest& r) {
    EXPECT_EQ(r.map_get().building(), "lab-a");
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    *ok.reply.mutable_map() = wire_map();
    return ok;
  };
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("vlp-admin-download-" + std::to_string(::getpid()) + ".json");
  CliRun r = run({"map", "download", "lab-a", "-o", out.string()}, &server);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_THAT(r.err, HasSubstr("version 7"));
  Expected<LedMap> back = read_map_file(out);
  std::filesystem::remove(out);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->leds.size(), 1u);
  EXPECT_EQ(back->leds[0].id, 9u);
  EXPECT_EQ(back->leds[0].position_m, Eigen::Vector3d(1.0, 2.0, 3.0));

  // Without -o the map goes to standard output, in the map-file format.
  r = run({"map", "download", "lab-a"}, &server);
  ASSERT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("\"vlp-map\""));
  EXPECT_TRUE(parse_map_json(r.out, "stdout").ok());
}

TEST(MapDownload, UnwritableOutputIsExitFive) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    *ok.reply.mutable_map() = wire_map();
    return ok;
  };
  CliRun r = run({"map", "download", "lab-a", "-o", "/nonexistent-dir/x/map.json"}, &server);
  EXPECT_EQ(r.code, kExitBadFile);
}

TEST(MapDownload, AnInvalidMapFromTheServerIsNotWritten) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    *ok.reply.mutable_map() = wire_map();
    ok.reply.mutable_map()->mutable_leds(0)->set_x_m(std::numeric_limits<double>::quiet_NaN());
    return ok;
  };
  CliRun r = run({"map", "download", "lab-a"}, &server);
  EXPECT_EQ(r.code, kExitConnection);
  EXPECT_THAT(r.err, HasSubstr("invalid map"));
  EXPECT_THAT(r.out, Not(HasSubstr("vlp-map")));
}

TEST(MapListAndDelete, PrintATableAndSendTheBuilding) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest& r) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    if (r.has_map_list()) {
      v1::MapSummary* a = ok.reply.mutable_map_list()->add_maps();
      a->set_building("lab-a");
      a->set_version(12);
      a->set_led_count(300);
      a->set_updated_unix_ns(1'700'000'000'000'000'000);
    }
    return ok;
  };
  CliRun r = run({"map", "list"}, &server);
  ASSERT_EQ(r.code, kExitOk);
  EXPECT_EQ(r.out,
            "BUILDING  VERSION  LEDS  UPDATED (UTC)\n"
            "lab-a          12   300  2023-11-14T22:13:20Z\n");

  r = run({"map", "delete", "lab-b"}, &server);
  ASSERT_EQ(r.code, kExitOk);
  ASSERT_EQ(server.requests.size(), 2u);
  EXPECT_EQ(server.requests[1].map_delete().building(), "lab-b");

  server.answer = [](const v1::AdminRequest&) { return refused(v1::RESULT_CODE_MAP_NOT_FOUND, "no map"); };
  EXPECT_EQ(run({"map", "delete", "lab-b"}, &server).code, kExitRefused);
}

TEST(SessionsAndStats, PrintWhatTheServerSays) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest& r) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    if (r.has_sessions()) {
      v1::SessionInfo* s = ok.reply.mutable_sessions()->add_sessions();
      s->set_session_id("s-1");
      s->set_robot_id("robot-7");
      s->set_building("lab-a");
      s->set_frames_received(1200);
      s->set_sync_policy(v1::SYNC_POLICY_FILTER);
    } else {
      ok.reply.mutable_stats()->set_frames_dropped(3);
      ok.reply.mutable_stats()->set_latency_p99_ms(4.25);
      ok.reply.mutable_stats()->set_uptime_ns(3'723'000'000'000);
    }
    return ok;
  };
  CliRun r = run({"sessions"}, &server);
  ASSERT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, HasSubstr("robot-7"));
  EXPECT_THAT(r.out, HasSubstr("1200"));
  EXPECT_THAT(r.out, HasSubstr("filter"));
  r = run({"stats"}, &server);
  ASSERT_EQ(r.code, kExitOk);
  EXPECT_THAT(r.out, ContainsRegex("frames dropped +3\n"));
  EXPECT_THAT(r.out, HasSubstr("4.25"));
  EXPECT_THAT(r.out, HasSubstr("01:02:03"));
}

TEST(PlanFrequencies, PrintsWholeRowPeriods) {
  CliRun r = run({"plan-frequencies", "--line-time-s", "2e-5", "--count", "4", "--min-hz", "1000", "--max-hz", "5000"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  // 5000 Hz at 20 us is 10 rows; 1000 Hz is 50 rows: both ends are used.
  EXPECT_THAT(r.out, HasSubstr("5000.00"));
  EXPECT_THAT(r.out, HasSubstr("1000.00"));
  EXPECT_THAT(r.out, HasSubstr("minimum separation"));
  EXPECT_THAT(r.out, HasSubstr("ROWS/PERIOD"));
}

TEST(PlanFrequencies, ImpossiblePlansAndMissingOptionsAreUsage) {
  EXPECT_EQ(run({"plan-frequencies", "--line-time-s", "2e-5", "--count", "4"}).code, kExitUsage);
  CliRun r = run({"plan-frequencies", "--line-time-s", "2e-5", "--count", "100", "--min-hz", "4900", "--max-hz", "5000"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_THAT(r.err, HasSubstr("plan-frequencies"));
}

// ---- survey status / finish -------------------------------------------------

CallResult survey_status_reply() {
  CallResult ok;
  ok.ok = true;
  ok.reply.set_result(v1::RESULT_CODE_OK);
  v1::SurveyStatus* s = ok.reply.mutable_survey_status();
  s->set_building("lab-a");
  s->set_robot_id("r7");
  s->set_robot_connected(true);
  s->set_frames(300);
  s->set_first_frame_t_ns(1'000'000'000);
  s->set_last_frame_t_ns(11'000'000'000);
  s->set_slam_poses(150);
  s->set_first_pose_t_ns(1'000'000'000);
  s->set_last_pose_t_ns(6'000'000'000);  // the poses stopped half way
  s->set_detections(280);
  s->set_modulated(200);
  s->set_modulated_with_pose(100);
  s->set_distance_driven_m(4.25);
  s->set_leds_found(1);
  v1::Led* led = s->add_leds();
  led->set_id(1);
  led->set_frequency_hz(1567.4);
  return ok;
}

TEST(SurveyStatus, PrintsCountsCoverageAndProvisionalLeds) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) { return survey_status_reply(); };
  CliRun r = run({"survey", "status", "lab-a"}, &server);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  ASSERT_EQ(server.requests.size(), 1u);
  EXPECT_EQ(server.requests[0].survey_status().building(), "lab-a");
  EXPECT_THAT(r.out, HasSubstr("fed by robot 'r7' (connected)"));
  EXPECT_THAT(r.out, ContainsRegex("frames +300"));
  EXPECT_THAT(r.out, ContainsRegex("with a SLAM pose \\(placeable\\) +100 \\(50.0 %\\)"));
  EXPECT_THAT(r.out, ContainsRegex("frames span covered by poses +50.0 %"));
  EXPECT_THAT(r.out, ContainsRegex("distance driven \\(m\\) +4.25"));
  EXPECT_THAT(r.out, ContainsRegex("1 +1567.40"));
}

TEST(SurveyDiscard, SendsTheBuildingAndSaysWhatWasDropped) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) { return survey_status_reply(); };
  CliRun r = run({"survey", "discard", "lab-a"}, &server);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  ASSERT_EQ(server.requests.size(), 1u);
  ASSERT_TRUE(server.requests[0].has_survey_discard());
  EXPECT_EQ(server.requests[0].survey_discard().building(), "lab-a");
  EXPECT_THAT(r.out, HasSubstr("discarded the survey of 'lab-a' fed by robot 'r7': 300 frames, 280 detections, "
                               "150 SLAM poses, 1 LEDs found"));
  EXPECT_THAT(r.err, HasSubstr("robot 'r7' was still connected"));

  server.answer = [](const v1::AdminRequest&) {
    return refused(v1::RESULT_CODE_INVALID_VALUE, "no survey of building 'lab-b' is running on this server");
  };
  r = run({"survey", "discard", "lab-b"}, &server);
  EXPECT_EQ(r.code, kExitRefused);
  EXPECT_THAT(r.err, HasSubstr("no survey of building 'lab-b'"));
  EXPECT_EQ(run({"survey", "discard"}, &server).code, kExitUsage);
}

TEST(SurveyFinish, SendsThePlacementAndWritesTheServersMapFile) {
  FakeServer server;
  server.answer = [](const v1::AdminRequest&) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    v1::SurveyFinished* f = ok.reply.mutable_survey_finished();
    f->set_report("1 LEDs found\n");
    LedMap map;
    map.building = "lab-a";
    map.leds.push_back(Led{1, 1567.4, Eigen::Vector3d(1.0, 2.0, 2.7), 0.15});
    f->set_map_file_json(map_to_json(map));
    f->set_uploaded(true);
    f->mutable_stored()->set_building("lab-a");
    f->mutable_stored()->set_version(4);
    f->mutable_stored()->set_led_count(1);
    return ok;
  };
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("vlp-survey-finish-" + std::to_string(::getpid()) + ".json");
  CliRun r = run({"survey", "finish", "lab-a", "--led-diameter-m", "0.15", "--led-count", "3", "--upload", "-o",
                  out.string()},
                 &server);
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const v1::SurveyFinish& sent = server.requests.at(0).survey_finish();
  EXPECT_EQ(sent.building(), "lab-a");
  EXPECT_TRUE(sent.upload());
  EXPECT_DOUBLE_EQ(sent.led_diameter_m(), 0.15);
  EXPECT_EQ(sent.ceiling_height_m(), 0.0);
  EXPECT_EQ(sent.led_count(), 3u);
  EXPECT_THAT(r.out, HasSubstr("1 LEDs found"));
  EXPECT_THAT(r.out, HasSubstr("uploaded map of 'lab-a': version 4, 1 LEDs"));
  auto back = read_map_file(out);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->leds.size(), 1u);
  std::filesystem::remove(out);
}

TEST(SurveyFinish, PlacementIsRequiredAndABadMapFileIsNotWritten) {
  FakeServer server;
  EXPECT_EQ(run({"survey", "finish", "lab-a"}, &server).code, kExitUsage);
  EXPECT_EQ(run({"survey", "finish", "lab-a", "--led-diameter-m", "0.15", "--ceiling-height-m", "2.7"}, &server).code,
            kExitUsage);
  EXPECT_TRUE(server.requests.empty());
  server.answer = [](const v1::AdminRequest&) {
    CallResult ok;
    ok.ok = true;
    ok.reply.set_result(v1::RESULT_CODE_OK);
    ok.reply.mutable_survey_finished()->set_map_file_json("{\"leds\": 3}");
    return ok;
  };
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("vlp-survey-bad-" + std::to_string(::getpid()) + ".json");
  CliRun r = run({"survey", "finish", "lab-a", "--ceiling-height-m", "2.7", "-o", out.string()}, &server);
  EXPECT_EQ(r.code, kExitConnection) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  server.answer = [](const v1::AdminRequest&) {
    return refused(v1::RESULT_CODE_INVALID_VALUE, "no survey of building 'lab-a' is running on this server");
  };
  r = run({"survey", "finish", "lab-a", "--ceiling-height-m", "2.7"}, &server);
  EXPECT_EQ(r.code, kExitRefused);
  EXPECT_THAT(r.err, HasSubstr("no survey of building 'lab-a'"));
}

}  // namespace
}  // namespace vlp::admin
