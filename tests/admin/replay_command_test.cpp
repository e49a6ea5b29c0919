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
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "evaluation/position_score.h"
#include "evaluation/truth_track.h"
#include "recording/recording_csv.h"
#include "recording/recording_reader.h"
#include "sim/recording_output.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace {

using ::testing::HasSubstr;

const std::string kToken = "replay-e2e-admin-token";

class TempDir {
 public:
  TempDir() {
    std::random_device random;
    path_ = std::filesystem::temp_directory_path() /
            ("vlp-admin-replay-" + std::to_string(::getpid()) + "-" + std::to_string(random()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::vector<char*> c_args(std::vector<std::string>& args) {
  std::vector<char*> out;
  for (std::string& a : args) out.push_back(a.data());
  out.push_back(nullptr);
  return out;
}

// vlp-server on 127.0.0.1, port 0; the port comes from its "listening on" line.
class ServerProcess {
 public:
  explicit ServerProcess(const std::filesystem::path& data_dir) {
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      ::close(out[0]);
      ::close(out[1]);
      const std::string log = (data_dir / "server.log").string();
      const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log_fd >= 0) ::dup2(log_fd, STDERR_FILENO);
      std::vector<std::string> args = {VLP_SERVER_BINARY, "--listen",      "127.0.0.1",       "--port",
                                       "0",               "--data-dir",    data_dir.string(), "--admin-token",
                                       kToken,            "--map-poll-ms", "100"};
      ::execv(VLP_SERVER_BINARY, c_args(args).data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_fd_ = out[0];
    port_ = wait_for_port(std::chrono::seconds(30));
  }

  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      for (int i = 0; i < 100 && pid_ > 0; ++i) {
        if (::waitpid(pid_, nullptr, WNOHANG) == pid_) pid_ = -1;
        else ::usleep(100'000);
      }
      if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
    if (out_fd_ >= 0) ::close(out_fd_);
  }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }

 private:
  int wait_for_port(std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::string seen;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buffer[256];
      const ssize_t n = ::read(out_fd_, buffer, sizeof buffer);
      if (n <= 0) return 0;
      seen.append(buffer, static_cast<std::size_t>(n));
      const std::size_t at = seen.find("listening on ");
      const std::size_t eol = at == std::string::npos ? at : seen.find('\n', at);
      if (eol != std::string::npos) {
        const std::string line = seen.substr(at, eol - at);
        return std::stoi(line.substr(line.rfind(':') + 1));
      }
    }
    return 0;
  }

  pid_t pid_ = -1;
  int out_fd_ = -1;
  int port_ = 0;
};

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct AdminRun {
  int code = -1;
  std::string out;
  std::string err;
};

AdminRun admin(const std::filesystem::path& scratch, std::vector<std::string> args) {
  const std::filesystem::path out = scratch / "admin.out";
  const std::filesystem::path err = scratch / "admin.err";
  args.insert(args.begin(), VLP_ADMIN_BINARY);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, STDOUT_FILENO);
    ::dup2(e, STDERR_FILENO);
    std::vector<std::string> environment = {"PATH=/usr/bin:/bin"};
    ::execve(VLP_ADMIN_BINARY, c_args(args).data(), c_args(environment).data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  AdminRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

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
  void SetUp() override { ASSERT_GT(server_.port(), 0) << "vlp-server did not start; see " << dir_.path(); }

  AdminRun run(std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server_.address(), "--token", kToken, "--timeout-s", "30"});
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

  TempDir dir_;
  ServerProcess server_{dir_.path()};
};

TEST_F(ReplayCommandTest, CropsOfAMovingRobotGivePositionsCloseToTruth) {
  replay_and_check("moving", 45, /*crops=*/true, 5.0);
}

TEST_F(ReplayCommandTest, FullFramesGoThroughOnBoardExtraction) {
  replay_and_check("grid", 2, /*crops=*/false, 5.0);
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
