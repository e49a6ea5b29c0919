// vlp-demo-fleet: the demo's simulated robots. N robots stream a simulated
// recording through the SDK to a running server at the real rate, with a
// live table of their positions and the error against truth, then a
// summary per robot. See docs/sdk.md.
//
//   vlp-demo-fleet --server HOST:PORT --robots N --duration-s S [--data-dir DIR]
//   vlp-demo-fleet --prepare-only [--data-dir DIR]   # render, print map.json's path

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "tools/demo_fleet/demo_recording.h"
#include "tools/demo_fleet/demo_robot.h"
#include "tools/demo_fleet/fleet_table.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;
constexpr int kMaxRobots = 200;
constexpr double kMaxDurationS = 24 * 3600.0;
constexpr auto kTableInterval = std::chrono::seconds(1);

std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int) { g_interrupted = true; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vlp-demo-fleet: simulated robots streaming through the SDK to a vlp server"};
  std::string server;
  int robots = 3;
  double duration_s = 30.0;
  vlp::demo::DemoRecordingOptions recording_options;
  std::string data_dir = "vlp-data";
  std::string credentials;
  bool prepare_only = false;
  app.add_option("--server", server, "the server, HOST:PORT");
  app.add_option("--robots", robots, "simulated robots")->check(CLI::Range(1, kMaxRobots));
  app.add_option("--duration-s", duration_s, "how long to stream")->check(CLI::Range(0.0, kMaxDurationS));
  app.add_option("--data-dir", data_dir, "where the rendered recording is cached");
  vlp::sdk::TlsOptions tls;
  app.add_option("--ca-file", tls.ca_file, "PEM: the CA the server's TLS certificate must chain to");
  app.add_option("--server-name", tls.server_name, "the name the server's certificate must carry (default: --server's host)");
  app.add_flag("--plain", tls.plaintext, "plain TCP, for a server configured with transport plain");
  app.add_option("--credentials", credentials, "a robot credential of the building (vlp-admin credentials make --role robot)");
  app.add_option("--frames", recording_options.frames, "frames of the recording (30 Hz; robots loop over it)")
      ->check(CLI::Range(1, vlp::demo::kMaxDemoFrames));
  app.add_option("--width", recording_options.width_px, "sensor width to render (0: the scenario's)");
  app.add_option("--height", recording_options.height_px, "sensor height to render");
  app.add_option("--seed", recording_options.seed, "simulator seed");
  app.add_option("--render-threads", recording_options.threads, "threads for the one-time rendering")
      ->check(CLI::Range(1, 64));
  app.add_flag("--prepare-only", prepare_only, "render (if not cached) and print the map.json path, then exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (!prepare_only && server.empty()) {
    std::fprintf(stderr, "vlp-demo-fleet: --server HOST:PORT is required\n");
    return kExitUsage;
  }
  if ((recording_options.width_px > 0) != (recording_options.height_px > 0)) {
    std::fprintf(stderr, "vlp-demo-fleet: --width and --height go together\n");
    return kExitUsage;
  }
  recording_options.data_dir = data_dir;

  auto recording = vlp::demo::prepare_demo_recording(recording_options);
  if (!recording.ok()) {
    std::fprintf(stderr, "vlp-demo-fleet: %s\n", recording.error().message.c_str());
    return kExitFailed;
  }
  const auto& demo = *recording;
  if (prepare_only) {
    std::printf("%s\n", (demo->dir / "map.json").c_str());
    return kExitOk;
  }
  const auto lit = std::count_if(demo->frames.begin(), demo->frames.end(),
                                 [](const vlp::demo::DemoFrame& f) { return !f.crops.empty(); });
  std::fprintf(stderr, "vlp-demo-fleet: %d robots, building %s, %zu frames (%td with light), %.0f s\n", robots,
               demo->recording.meta.building.c_str(), demo->frames.size(), lit, duration_s);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::vector<std::unique_ptr<vlp::demo::DemoRobot>> fleet;
  for (int i = 0; i < robots; ++i) {
    vlp::demo::DemoRobotOptions options;
    options.robot_id = "robot-" + std::to_string(i + 1);
    options.server = server;
    options.credentials = credentials;
    options.tls = tls;
    // Spread the robots along the recording so the table shows different places.
    options.start_fraction = static_cast<double>(i) / static_cast<double>(robots);
    auto robot = std::make_unique<vlp::demo::DemoRobot>(demo, options);
    std::string why;
    if (!robot->start(&why)) {
      std::fprintf(stderr, "vlp-demo-fleet: %s: %s\n", options.robot_id.c_str(), why.c_str());
      return kExitFailed;
    }
    fleet.push_back(std::move(robot));
  }

  vlp::demo::FleetTable table(stdout);
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(duration_s));
  auto last_print = start;
  while (!g_interrupted && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_until(std::min(end, last_print + kTableInterval));
    const auto now = std::chrono::steady_clock::now();
    std::vector<vlp::demo::RobotSnapshot> snapshots;
    for (const auto& robot : fleet) snapshots.push_back(robot->snapshot());
    table.print(snapshots, std::chrono::duration<double>(now - last_print).count());
    last_print = now;
  }

  for (auto& robot : fleet) robot->stop();
  std::vector<vlp::demo::RobotSummary> summaries;
  std::uint64_t positions = 0;
  for (const auto& robot : fleet) {
    summaries.push_back(robot->summary());
    positions += summaries.back().positions;
  }
  vlp::demo::print_summary(stdout, summaries);
  if (positions == 0) {
    std::fprintf(stderr, "vlp-demo-fleet: no position came back from %s\n", server.c_str());
    return kExitFailed;
  }
  return kExitOk;
}
