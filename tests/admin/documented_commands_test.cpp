// Every command of docs/admin-cli.md, run as the doc shows it: the
// vlp-admin binary, against vlp-server on port 0 where it needs one. The
// commands the other end-to-end tests already run that way are named here
// so that the list stays complete:
//   map upload / download / list / delete, sessions, stats: end_to_end_test.cpp
//   replay (--fast, --rate), replay --survey, survey status / finish / discard:
//     replay_command_test.cpp, tests/system/survey_stream_test.cpp
// and this file runs plan-frequencies, calibrate and credentials make / list
// / revoke.
#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "recording/map_file.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "tests/admin/admin_processes.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using vlp::admin::testing::admin;
using vlp::admin::testing::AdminRun;
using vlp::admin::testing::ServerProcess;
using vlp::admin::testing::TempDir;
using ::testing::ContainsRegex;
using ::testing::MatchesRegex;

// A short survey at half resolution, as tests/calibration/end_to_end_test.cpp
// renders it: the robot passes under the first LEDs.
constexpr int kSurveyFrames = 270;

class DocumentedCommands : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new TempDir("vlp-admin-documented-");
    vlp::sim::ScenarioOptions so;
    so.size = kSurveyFrames;
    so.width_px = 1024;
    so.height_px = 768;
    auto spec = vlp::sim::make_scenario("survey", so);
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto simulation = vlp::sim::Simulation::create(*spec, vlp::sim::SimulationOptions{});
    ASSERT_TRUE(simulation.ok()) << simulation.error().message;
    vlp::sim::OutputOptions out;
    out.crops = true;
    out.threads = 2;
    auto written = vlp::sim::write_recording(*simulation, survey(), out);
    ASSERT_TRUE(written.ok()) << written.error().message;
  }
  static void TearDownTestSuite() {
    delete scratch_;
    scratch_ = nullptr;
  }
  static fs::path survey() { return scratch_->path() / "survey"; }
  static AdminRun run(std::vector<std::string> args) { return admin(scratch_->path(), std::move(args)); }

  static TempDir* scratch_;
};

TempDir* DocumentedCommands::scratch_ = nullptr;

// docs/admin-cli.md, "plan-frequencies": the example's lines as printed.
TEST_F(DocumentedCommands, PlanFrequenciesPrintsTheDocumentedPlan) {
  AdminRun r = run({"plan-frequencies", "--line-time-s", "2.9e-5", "--count", "8", "--min-hz", "1500", "--max-hz",
                    "5000"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("#  ROWS/PERIOD  PERIOD (us)  FREQUENCY (Hz)"));
  EXPECT_THAT(r.out, HasSubstr("1           22      638.000         1567.40"));
  EXPECT_THAT(r.out, HasSubstr("2           20      580.000         1724.14"));
  EXPECT_THAT(r.out, HasSubstr("8            7      203.000         4926.11"));
  EXPECT_THAT(r.out, HasSubstr("line time 29.000 us; minimum separation 2 rows, 156.74 Hz"));
  EXPECT_THAT(r.out, HasSubstr("a decoder tolerance below +-78.37 Hz tells every pair apart"));

  // "A plan that cannot be met ... is a usage error (exit 2) with the reason."
  r = run({"plan-frequencies", "--line-time-s", "2.9e-5", "--count", "40", "--min-hz", "1500", "--max-hz", "1600"});
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(r.err.empty());
}

// docs/admin-cli.md and docs/calibration.md, "calibrate": both placement
// options, with the comparison and the picture, as the docs show them.
TEST_F(DocumentedCommands, CalibrateBuildsTheMapOfASurvey) {
  const fs::path map = scratch_->path() / "map.json";
  const fs::path picture = scratch_->path() / "survey.png";
  AdminRun r = run({"calibrate", survey().string(), "-o", map.string(), "--led-diameter-m", "0.15", "--compare",
                    (survey() / "reference-map.json").string(), "--picture", picture.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto written = vlp::read_map_file(map, vlp::MapValidationOptions{0.0, 0.0});
  ASSERT_TRUE(written.ok()) << written.error().message;
  EXPECT_EQ(written->building, "sim");  // the recording's
  EXPECT_GE(written->leds.size(), 1u);
  EXPECT_TRUE(fs::exists(picture));
  EXPECT_THAT(r.err, HasSubstr("wrote " + map.string()));
  EXPECT_THAT(r.out, HasSubstr("reference"));  // the comparison report

  const fs::path other = scratch_->path() / "map-2.json";
  r = run({"calibrate", survey().string(), "-o", other.string(), "--ceiling-height-m", "2.73", "--building", "lab-b",
           "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto renamed = vlp::read_map_file(other, vlp::MapValidationOptions{0.0, 0.0});
  ASSERT_TRUE(renamed.ok()) << renamed.error().message;
  EXPECT_EQ(renamed->building, "lab-b");
  for (const vlp::Led& led : renamed->leds) EXPECT_DOUBLE_EQ(led.position_m.z(), 2.73);
}

TEST_F(DocumentedCommands, CalibrateRefusesWhatTheDocsRefuse) {
  const fs::path map = scratch_->path() / "refused.json";
  // Exactly one of the placement options.
  AdminRun r = run({"calibrate", survey().string(), "-o", map.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--ceiling-height-m"));
  // A folder that is not a recording: exit 5, naming it.
  r = run({"calibrate", (scratch_->path() / "nowhere").string(), "-o", map.string(), "--led-diameter-m", "0.15"});
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_THAT(r.err, HasSubstr("nowhere"));
  // A building name the map format cannot hold.
  r = run({"calibrate", survey().string(), "-o", map.string(), "--led-diameter-m", "0.15", "--building",
           std::string(300, 'b')});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("building"));
  EXPECT_FALSE(fs::exists(map));
}

// docs/admin-cli.md, "credentials make / list / revoke": the bootstrap token
// makes the first server-admin credential, that one a robot credential;
// the list shows both without secrets; a revoke ends the robot's access.
TEST_F(DocumentedCommands, CredentialsAreMadeListedAndRevokedAsDocumented) {
  const std::string bootstrap = "documented-bootstrap-admin-token";
  TempDir dir("vlp-admin-documented-credentials-");
  ServerProcess server(dir.path(), bootstrap);
  ASSERT_GT(server.port(), 0) << "see " << dir.path();
  const auto as = [&](const std::string& token, std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server.address(), "--token", token});
    return admin(dir.path(), std::move(args));
  };
  const std::string kToken = "vlp1\\.[0-9a-f]{16}\\.[A-Za-z0-9_-]{43}\n";

  AdminRun r = as(bootstrap, {"credentials", "make", "--role", "server-admin", "--name", "alice"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, MatchesRegex(kToken)) << "the token alone on stdout";
  EXPECT_THAT(r.err, HasSubstr("made credential 'alice' (server-admin, key id "));
  EXPECT_THAT(r.err, HasSubstr("shown this once"));
  const std::string alice = r.out.substr(0, r.out.size() - 1);

  r = as(alice, {"credentials", "make", "--role", "robot", "--building", "lab-a", "--name", "lab-a-robots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, MatchesRegex(kToken));
  EXPECT_THAT(r.err, HasSubstr("made credential 'lab-a-robots' (robot of 'lab-a', key id "));
  const std::string robots = r.out.substr(0, r.out.size() - 1);

  r = as(alice, {"credentials", "list"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("NAME          ROLE          BUILDING  KEY ID            CREATED (UTC)         REVOKED (UTC)"));
  EXPECT_THAT(r.out, ContainsRegex("alice +server-admin +\\* +[0-9a-f]{16} +[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:]{8}Z +-"));
  EXPECT_THAT(r.out, ContainsRegex("lab-a-robots +robot +lab-a +" + robots.substr(5, 16)));
  EXPECT_EQ(r.out.find(robots.substr(22)), std::string::npos) << "no secret in the list";

  // The bootstrap token makes credentials and nothing else.
  r = as(bootstrap, {"map", "list"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_PERMISSION_DENIED"));
  // "An unknown role, or a building the role cannot have (or lacks), is exit 2"; "a name in use is exit 4".
  r = as(alice, {"credentials", "make", "--role", "admin", "--name", "x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("server-admin"));
  r = as(alice, {"credentials", "make", "--role", "robot", "--name", "x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("needs a building"));
  r = as(alice, {"credentials", "make", "--role", "read-only", "--name", "alice"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_INVALID_VALUE"));

  r = as(alice, {"credentials", "revoke", "lab-a-robots"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ContainsRegex("revoked credential 'lab-a-robots' \\(robot of 'lab-a', key id [0-9a-f]{16}\\) at "
                                   "[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:]{8}Z; its live sessions end"));
  r = as(alice, {"credentials", "list"});
  EXPECT_THAT(r.out, ContainsRegex("lab-a-robots +robot +lab-a +[0-9a-f]{16} +[0-9T:-]+Z +[0-9]{4}-"));
  r = as(alice, {"credentials", "revoke", "nobody"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("nobody"));
  // A revoked admin credential is refused at its next request.
  r = as(alice, {"credentials", "revoke", "alice"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = as(alice, {"stats"});
  EXPECT_EQ(r.code, 4);
  EXPECT_THAT(r.err, HasSubstr("RESULT_CODE_AUTHENTICATION_FAILED"));
}

// docs/server.md: the deploy/ example's placeholder tokens stop the server
// unless the test flag is given, and then it says so loudly.
TEST_F(DocumentedCommands, TheServerRefusesPlaceholderTokensUnlessToldItIsATest) {
  TempDir dir("vlp-admin-documented-tokens-");
  ServerProcess refused(dir.path(), "change-me-admin");
  EXPECT_EQ(refused.port(), 0);
  EXPECT_THAT(vlp::admin::testing::slurp(dir.path() / "server.log"), HasSubstr("admin_token"));
  refused.stop();
  TempDir test_dir("vlp-admin-documented-test-tokens-");
  ServerProcess allowed(test_dir.path(), "change-me-admin", {"--allow-test-tokens"});
  EXPECT_GT(allowed.port(), 0);
  EXPECT_FALSE(allowed.admin_credential().empty()) << allowed.last_make().err;
  EXPECT_THAT(vlp::admin::testing::slurp(test_dir.path() / "server.log"), HasSubstr("TEST TOKENS ALLOWED"));
}

}  // namespace
