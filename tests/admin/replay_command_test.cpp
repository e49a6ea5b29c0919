// vlp-admin replay, the binary, against vlp-server, the binary, on port 0
// with a temporary database: a tiny simulated recording streamed through
// the SDK, its positions.csv checked against truth; and the exit code of a
// folder that is not a recording. The helpers follow end_to_end_test.cpp.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "evaluation/answer_comparison.h"
#include "evaluation/position_score.h"
#include "evaluation/truth_track.h"
#include "recording/recording_csv.h"
#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"
#include "storage/map_store.h"
#include "tests/admin/admin_processes.h"
#include "tools/netcut/cutting_proxy.h"
#include "tools/replay/replay.h"

namespace {

using ::testing::HasSubstr;
using vlp::admin::testing::AdminRun;
using vlp::admin::testing::ServerProcess;
using vlp::admin::testing::TempDir;
using vlp::admin::testing::admin;
using vlp::admin::testing::slurp;

const std::string kToken = "replay-e2e-bootstrap-admin-token";


// A simulated recording of `scenario` with `size` frames (stops for grid).
void simulate(const std::string& scenario, int size, bool crops, const std::filesystem::path& dir) {
  vlp::sim::ScenarioOptions options;
  options.size = size;
  auto spec = vlp::sim::make_scenario(scenario, options);
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto simulation = vlp::sim::Simulation::create(*spec, vlp::sim::SimulationOptions{});
  ASSERT_TRUE(simulation.ok()) << simulation.error().message;
  vlp::sim::OutputOptions out;
  out.crops = crops;
  out.threads = 2;
  auto written = vlp::sim::write_recording(*simulation, dir, out);
  ASSERT_TRUE(written.ok()) << written.error().message;
}

class ReplayCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_GT(server_.port(), 0) << "vlp-server did not start; see " << dir_.path();
    ASSERT_FALSE(server_.admin_credential().empty()) << server_.last_make().err;
  }

  // A replay presents a robot credential of the recording's building (made
  // once per building); other commands the server-admin one.
  // `server`: where vlp-admin connects ("": the server itself).
  AdminRun run(std::vector<std::string> args, std::string server = "") {
    if (args.size() > 1 && args[0] == "replay") {
      auto recording = vlp::read_recording(args[1]);
      if (recording.ok()) {
        std::string& token = robot_credentials_[recording->meta.building];
        if (token.empty()) token = server_.make_credential("robot", recording->meta.building, "robots-" + recording->meta.building);
        args.insert(args.end(), {"--credentials", token});
      }
    }
    if (server.empty()) server = server_.address();
    args.insert(args.begin(), {"--server", server, "--token", server_.admin_credential(), "--timeout-s", "30"});
    return admin(dir_.path(), std::move(args));
  }

  // Simulates, uploads the map, replays with --fast and checks positions.csv
  // against truth.csv.
  void replay_and_check(const std::string& scenario, int size, bool crops, double max_mean_error_cm) {
    const std::filesystem::path rec_dir = dir_.path() / "recording";
    const std::filesystem::path out_dir = dir_.path() / "out";
    simulate(scenario, size, crops, rec_dir);
    if (HasFatalFailure()) return;
    AdminRun r = run({"map", "upload", (rec_dir / "map.json").string()});
    ASSERT_EQ(r.code, 0) << r.err;

    r = run({"replay", rec_dir.string(), "--fast", "-o", out_dir.string(), "--robot-id", "replay-test"});
    ASSERT_EQ(r.code, 0) << r.err << r.out;
    EXPECT_THAT(r.err, HasSubstr("100 %"));  // the last progress line
    EXPECT_THAT(r.out, HasSubstr("positions against truth"));  // the score table: truth.csv exists

    auto recording = vlp::read_recording(rec_dir);
    ASSERT_TRUE(recording.ok()) << recording.error().message;
    std::vector<vlp::TimeNs> frame_times;
    for (const vlp::FrameRow& f : recording->frames) {
      if (frame_times.empty() || frame_times.back() != f.t_ns) frame_times.push_back(f.t_ns);
    }
    auto positions = vlp::read_positions_csv(out_dir / "positions.csv");
    ASSERT_TRUE(positions.ok()) << positions.error().message;

    // Every frame was answered: "N positions, M without a fix" adds up.
    std::smatch m;
    const std::regex summary("replayed ([0-9]+) frames .*: ([0-9]+) positions, ([0-9]+) without a fix");
    ASSERT_TRUE(std::regex_search(r.out, m, summary)) << r.out;
    EXPECT_EQ(std::stoul(m[1]), frame_times.size());
    EXPECT_EQ(std::stoul(m[2]), positions->size());
    EXPECT_EQ(std::stoul(m[2]) + std::stoul(m[3]), frame_times.size()) << r.out;
    ASSERT_FALSE(positions->empty());
    for (const vlp::PositionRow& p : *positions) {
      EXPECT_TRUE(std::binary_search(frame_times.begin(), frame_times.end(), p.t_ns)) << p.t_ns;
    }

    vlp::evaluation::TruthTrack truth(recording->truth);
    const auto score = vlp::evaluation::score_positions(*positions, truth, frame_times);
    const auto* all = score.find("all");
    ASSERT_NE(all, nullptr);
    EXPECT_EQ(all->scored, positions->size());
    EXPECT_LT(all->horizontal_error_cm.mean, max_mean_error_cm);
    // The first frames may precede enough yaw; from the first fix on, every frame has one.
    EXPECT_EQ(all->coverage_after_first_fix, 1.0);
  }

  TempDir dir_{"vlp-admin-replay-"};
  ServerProcess server_{dir_.path(), kToken};
  std::map<std::string, std::string> robot_credentials_;
};

TEST_F(ReplayCommandTest, CropsOfAMovingRobotGivePositionsCloseToTruth) {
  replay_and_check("moving", 45, /*crops=*/true, 5.0);
}

TEST_F(ReplayCommandTest, FullFramesGoThroughOnBoardExtraction) {
  replay_and_check("grid", 2, /*crops=*/false, 5.0);
}

// Issue 12: the server's answers do not depend on how fast the robot's
// messages arrive. A moving robot turning between frames, streamed at full
// speed ten times (and once with samples not held on board), gets exactly
// vlp-replay's answers each time. All runs are the same robot id: a replay
// neither starts from nor stores what the server learnt about it (its
// mount), as vlp-replay starts from nothing (Hello.learning EPHEMERAL).
TEST_F(ReplayCommandTest, FullSpeedReplaysGiveTheOfflineAnswersEveryTime) {
  const std::filesystem::path rec_dir = dir_.path() / "recording";
  simulate("moving", 60, /*crops=*/false, rec_dir);
  if (HasFatalFailure()) return;
  auto recording = vlp::read_recording(rec_dir);
  ASSERT_TRUE(recording.ok()) << recording.error().message;
  auto offline = vlp::replay::replay_recording(*recording, vlp::replay::ReplayOptions{});
  ASSERT_TRUE(offline.ok()) << offline.error().message;
  ASSERT_GT(offline->stats.vlp_fixes, 20u);
  AdminRun r = run({"map", "upload", (rec_dir / "map.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  constexpr int kRuns = 10;
  for (int i = 0; i <= kRuns; ++i) {
    const std::filesystem::path out_dir = dir_.path() / ("out-" + std::to_string(i));
    std::vector<std::string> args = {"replay", rec_dir.string(), "--fast", "-o", out_dir.string()};
    if (i == kRuns) args.insert(args.end(), {"--sample-hold-ms", "0"});
    r = run(args);
    ASSERT_EQ(r.code, 0) << r.err << r.out;
    auto online = vlp::read_positions_csv(out_dir / "positions.csv");
    ASSERT_TRUE(online.ok()) << online.error().message;
    const vlp::evaluation::AnswerComparison c = vlp::evaluation::compare_answers(offline->positions, *online);
    EXPECT_TRUE(c.same()) << "run " << i << ": " << vlp::evaluation::format_comparison(c);
  }
}

// Issue 12: a reconnect in the middle costs no answer. The robot's link
// drops three times (a proxy closes it); each time the SDK reconnects and
// resends what was unanswered, and the server continues the robot's
// positioning (server/robot_continuity.h): the answers are vlp-replay's, as
// those of an unbroken session are. (A new pipeline at each reconnect would
// lose the last fix that odometry carries and the yaw filter's state.)
TEST_F(ReplayCommandTest, AReconnectInTheMiddleGivesTheOfflineAnswers) {
  const std::filesystem::path rec_dir = dir_.path() / "recording";
  simulate("moving", 150, /*crops=*/true, rec_dir);
  if (HasFatalFailure()) return;
  auto recording = vlp::read_recording(rec_dir);
  ASSERT_TRUE(recording.ok()) << recording.error().message;
  auto offline = vlp::replay::replay_recording(*recording, vlp::replay::ReplayOptions{});
  ASSERT_TRUE(offline.ok()) << offline.error().message;
  AdminRun r = run({"map", "upload", (rec_dir / "map.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto replay_through = [&](vlp::netcut::CuttingProxy& proxy, const std::string& out) {
    return run({"replay", rec_dir.string(), "--fast", "-o", (dir_.path() / out).string()},
               "127.0.0.1:" + std::to_string(proxy.port()));
  };
  const auto same_as_offline = [&](const std::string& out) {
    auto online = vlp::read_positions_csv(dir_.path() / out / "positions.csv");
    ASSERT_TRUE(online.ok()) << online.error().message;
    const vlp::evaluation::AnswerComparison c = vlp::evaluation::compare_answers(offline->positions, *online);
    EXPECT_TRUE(c.same()) << out << ": " << vlp::evaluation::format_comparison(c);
  };
  // Through the proxy, unbroken: how many bytes the robot sends.
  std::uint64_t total_bytes = 0;
  {
    vlp::netcut::CuttingProxy proxy(static_cast<std::uint16_t>(server_.port()), vlp::netcut::CutRule{0, {}, 0});
    r = replay_through(proxy, "unbroken");
    ASSERT_EQ(r.code, 0) << r.err << r.out;
    total_bytes = proxy.bytes_up();
  }
  same_as_offline("unbroken");
  ASSERT_GT(total_bytes, 0u);
  // Cut at each quarter: the same answers.
  vlp::netcut::CuttingProxy proxy(static_cast<std::uint16_t>(server_.port()),
                                   vlp::netcut::CutRule{total_bytes / 4, {}, 3});
  r = replay_through(proxy, "cut");
  const auto server_log = [&] {
    std::ifstream log(dir_.path() / "server.log");
    return std::string((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  };
  ASSERT_EQ(r.code, 0) << r.err << r.out << "\nserver log:\n" << server_log();
  EXPECT_EQ(proxy.cuts(), 3);
  EXPECT_GE(proxy.connections(), 4);
  same_as_offline("cut");
  EXPECT_THAT(server_log(), HasSubstr("continues the positioning of its previous connection"));
}

// What the server learns about a robot (its mount's tilt, its yaw bias)
// is kept in the store under its building and robot id, and the robot's
// next session goes on from it rather than from zero; a replay without
// --keep-learning neither uses nor changes it.
TEST_F(ReplayCommandTest, TheServerKeepsWhatItLearntAboutARobotForItsNextSession) {
  const std::filesystem::path rec_dir = dir_.path() / "recording";
  simulate("grid", 2, /*crops=*/true, rec_dir);
  if (HasFatalFailure()) return;
  auto recording = vlp::read_recording(rec_dir);
  ASSERT_TRUE(recording.ok()) << recording.error().message;
  ASSERT_TRUE(recording->map.has_value());
  const std::string building = recording->map->building;
  AdminRun r = run({"map", "upload", (rec_dir / "map.json").string()});
  ASSERT_EQ(r.code, 0) << r.err;

  // The store is written at most a second after a session ends.
  const auto stored_fixes = [&]() -> int {
    auto store = vlp::storage::MapStore::open(dir_.path() / "maps.db");
    if (!store.ok()) return -1;
    auto learning = (*store)->get_robot_learning(building, "learner");
    if (!learning.ok() || !*learning) return 0;
    return (*learning)->mount.fixes_used;
  };
  const auto wait_for_fixes_above = [&](int floor) {
    int fixes = stored_fixes();
    for (int i = 0; i < 50 && fixes <= floor; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      fixes = stored_fixes();
    }
    return fixes;
  };
  const auto replay = [&](const std::string& out, bool keep) {
    std::vector<std::string> args = {"replay", rec_dir.string(), "--fast", "-o", (dir_.path() / out).string(),
                                     "--robot-id", "learner"};
    if (keep) args.push_back("--keep-learning");
    return run(args);
  };
  r = replay("first", /*keep=*/true);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const int after_first = wait_for_fixes_above(0);
  ASSERT_GT(after_first, 0);
  r = replay("second", /*keep=*/true);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  const int after_second = wait_for_fixes_above(after_first);
  // The second session started from the first one's fixes.
  EXPECT_GT(after_second, after_first + after_first / 2);
  // Settled: the session's last offer is written too.
  const auto settled_fixes = [&] {
    int fixes = stored_fixes();
    for (int i = 0; i < 10; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1200));
      const int again = stored_fixes();
      if (again == fixes) break;
      fixes = again;
    }
    return fixes;
  };
  const int settled = settled_fixes();

  // Without --keep-learning: vlp-replay's answers (which start from zero),
  // and the stored state is left as it was (the saver writes within 1 s).
  r = replay("ephemeral", /*keep=*/false);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  auto offline = vlp::replay::replay_recording(*recording, vlp::replay::ReplayOptions{});
  ASSERT_TRUE(offline.ok()) << offline.error().message;
  auto online = vlp::read_positions_csv(dir_.path() / "ephemeral" / "positions.csv");
  ASSERT_TRUE(online.ok()) << online.error().message;
  const vlp::evaluation::AnswerComparison c = vlp::evaluation::compare_answers(offline->positions, *online);
  EXPECT_TRUE(c.same()) << vlp::evaluation::format_comparison(c);
  EXPECT_EQ(settled_fixes(), settled);
}

TEST_F(ReplayCommandTest, AFolderThatIsNotARecordingIsExitFive) {
  const std::filesystem::path not_a_recording = dir_.path() / "not-a-recording";
  std::filesystem::create_directories(not_a_recording);
  std::ofstream(not_a_recording / "notes.txt") << "hello\n";
  AdminRun r = run({"replay", not_a_recording.string(), "--fast"});
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_THAT(r.err, HasSubstr("recording.json"));
  EXPECT_FALSE(std::filesystem::exists(not_a_recording / "positions.csv"));

  r = run({"replay", (dir_.path() / "no-such-folder").string()});
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no-such-folder"));
}

TEST_F(ReplayCommandTest, RateAndFastTogetherAreAUsageError) {
  AdminRun r = run({"replay", dir_.path().string(), "--fast", "--rate", "2"});
  EXPECT_EQ(r.code, 2) << r.err;
}

}  // namespace
