// vlp-loadgen: N simulated robots against a vlp-server over loopback, from
// one process and one io_context (docs/benchmarks.md).
//
//   vlp-loadgen --spawn-server --certificates DIR --robots 300 --rate-hz 30 --yaw-hz 100 --duration-s 30
//   vlp-loadgen --spawn-server --plain --robots 300 ...       (plain TCP, for the TLS cost)
//   vlp-loadgen --server 127.0.0.1:7700 --ca-file ca.pem --admin-token T --robots 50 --duration-s 10
//   vlp-loadgen --spawn-server --certificates DIR --idle-connections 1000
//
// Reports fixes per second, p50/p99/max frame-to-position latency (frame
// sent to answer received), dropped frames, and the server's CPU and memory
// from /proc (with --spawn-server, or --server-pid).

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

#include "admin/admin_client.h"
#include "proto/conversions.h"
#include "proto/framing.h"
#include "tools/loadgen/feed_subscriber.h"
#include "tools/loadgen/late_answers.h"
#include "tools/loadgen/prepared_scene.h"
#include "tools/loadgen/server_process.h"
#include "tools/loadgen/simulated_robot.h"
#include "transport/tls_context.h"

namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using namespace vlp;
using namespace vlp::loadgen;

constexpr std::uint32_t kMaxReplyBytes = 16u << 20;

// One admin request (vlp-admin's client, so over the same transport as the
// robots); the reply, which must be OK.
Expected<v1::AdminReply> admin_call(const admin::AdminClientOptions& server, const std::string& token,
                                    v1::AdminRequest request, const std::string& what) {
  admin::AdminClientOptions options = server;
  options.token = token;
  const admin::CallResult result = admin::AdminClient::create(std::move(options))->call(std::move(request));
  if (!result.ok) return make_error(ErrorCode::kIoError, what + ": " + result.error.message);
  if (result.reply.result() != v1::RESULT_CODE_OK) {
    return make_error(ErrorCode::kInvalidArgument, what + " refused: " + result.reply.message());
  }
  return result.reply;
}

// Uploads the scene's map.
Status upload_map(const admin::AdminClientOptions& server, const std::string& token, const LedMap& map) {
  v1::AdminRequest request;
  *request.mutable_map_put()->mutable_map() = proto::ToProto(map);
  Expected<v1::AdminReply> reply = admin_call(server, token, std::move(request), "map upload");
  if (!reply) return reply.error();
  return Status::Ok();
}

// A credential made with `token` (a spawned server's bootstrap token); its text.
Expected<std::string> make_credential(const admin::AdminClientOptions& server, const std::string& token, const std::string& role,
                                      const std::string& building, const std::string& name) {
  v1::AdminRequest request;
  request.mutable_credential_make()->set_role(role);
  request.mutable_credential_make()->set_building(building);
  request.mutable_credential_make()->set_name(name);
  Expected<v1::AdminReply> reply = admin_call(server, token, std::move(request), "credentials make " + name);
  if (!reply) return reply.error();
  return reply->credential_made().token();
}

// A spawned server's bootstrap token: random, never written anywhere.
std::string random_token() {
  std::random_device random;
  std::string token = "loadgen-";
  constexpr std::string_view kDigits = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) token.push_back(kDigits[random() % 16]);
  return token;
}

double percentile_ms(std::vector<std::uint32_t>& sorted_us, double q) {
  if (sorted_us.empty()) return 0.0;
  const auto i = static_cast<std::size_t>(q * static_cast<double>(sorted_us.size() - 1));
  return sorted_us[i] * 1e-3;
}

// How many answers were late and when their frames were sent (see
// late_answers.h): tells a freeze of the machine from a server short of CPU.
void print_late_answers(const LoadStats& stats, double late_ms) {
  constexpr std::size_t kMaxBurstsShown = 8;
  const LateAnswers late =
      find_late_answers(stats.latencies_us, stats.sent_ms, static_cast<std::uint32_t>(late_ms * 1e3));
  // percentile_ms(0.99) reads sorted[floor(0.99 (n - 1))]: the answers above that index may be late.
  const std::size_t allowed =
      late.samples == 0 ? 0 : (late.samples - 1) - static_cast<std::size_t>(0.99 * static_cast<double>(late.samples - 1));
  std::printf("answers over %g ms: %zu of %zu (%.2f %%; a p99 under %g ms allows %zu), in %zu bursts\n", late_ms,
              late.late, late.samples,
              late.samples ? 100.0 * static_cast<double>(late.late) / static_cast<double>(late.samples) : 0.0, late_ms,
              allowed, late.bursts.size());
  for (const LateBurst& b : largest_bursts(late.bursts, kMaxBurstsShown)) {
    std::printf("  sent %.1f-%.1f s: %zu answers, worst %.1f ms\n", b.first_window_ms * 1e-3, b.end_ms * 1e-3,
                b.answers, b.worst_us * 1e-3);
  }
}

bool write_latency_csv(const LoadStats& stats, const std::string& path) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) return false;
  std::fprintf(out, "sent_ms,latency_us\n");
  for (std::size_t i = 0; i < stats.latencies_us.size(); ++i) {
    std::fprintf(out, "%u,%u\n", stats.sent_ms[i], stats.latencies_us[i]);
  }
  return std::fclose(out) == 0;
}

std::string default_server_binary() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  // Build tree: build/tools/loadgen/vlp-loadgen next to build/server/vlp-server.
  const auto candidate = self.parent_path().parent_path().parent_path() / "server" / "vlp-server";
  if (!ec && std::filesystem::exists(candidate)) return candidate.string();
  return "vlp-server";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vlp-loadgen: simulated robots against a vlp-server"};
  std::string server = "127.0.0.1:7700";
  std::string admin_token;
  std::string credentials;
  std::string server_binary = default_server_binary();
  int robots = 10;
  int idle_connections = 0;
  double rate_hz = 30.0;
  double yaw_hz = 100.0;
  double sample_hold_ms = 50.0;
  double duration_s = 10.0;
  double warmup_s = 2.0;
  int stops = 8;
  int server_pid = 0;
  std::uint32_t worker_threads = 0;
  std::vector<std::string> server_args;
  bool spawn = false;
  int feed_subscribers = 0;
  bool upload = true;
  std::string encoding = "zstd";  // the SDK's default (RoiExtractionOptions::crop_encoding)
  double late_ms = 20.0;
  std::string latency_csv;
  bool plain = false;
  std::string certificates;
  transport::TlsClientSettings tls;
  app.add_option("--server", server, "HOST:PORT of a running server");
  app.add_flag("--plain", plain, "plain TCP instead of TLS (a spawned server gets --transport plain)");
  app.add_option("--certificates", certificates,
                 "a folder made by scripts/make-test-certificates.sh: a spawned server uses its server.pem and "
                 "server.key, the robots verify with its ca.pem");
  app.add_option("--ca-file", tls.ca_file, "PEM: the CA the server's certificate must chain to (a running server)");
  app.add_option("--server-name", tls.server_name, "the name the server's certificate must carry (default: --server's host)");
  app.add_flag("--spawn-server", spawn, "start vlp-server on port 0 with a temporary database");
  app.add_option("--server-binary", server_binary, "vlp-server to spawn");
  app.add_option("--server-pid", server_pid, "pid of a running server, for its CPU and memory");
  app.add_option("--admin-token", admin_token,
                 "a map-writer or server-admin credential for the map upload (with --spawn-server: made)");
  app.add_option("--credentials", credentials,
                 "the robots' credential: a robot credential of the scene's building (with --spawn-server: made)");
  app.add_option("--robots", robots, "streaming robots")->check(CLI::Range(0, 5000));
  app.add_option("--feed-subscribers", feed_subscribers,
                 "live feed WebSocket subscribers of the scene's building (with --spawn-server; read-only credential)")
      ->check(CLI::Range(0, 64));
  app.add_option("--idle-connections", idle_connections, "robots that only say Hello and ping")
      ->check(CLI::Range(0, 20000));
  app.add_option("--rate-hz", rate_hz, "frames per second per robot")->check(CLI::Range(1.0, 200.0));
  app.add_option("--yaw-hz", yaw_hz, "yaw samples per second per robot")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--sample-hold-ms", sample_hold_ms,
                 "yaw waits up to this long for the next frame's write, as the SDK's sample_hold (0: a write per sample)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--duration-s", duration_s, "measured seconds")->check(CLI::Range(1.0, 3600.0));
  app.add_option("--warmup-s", warmup_s, "seconds before measuring")->check(CLI::Range(0.0, 60.0));
  app.add_option("--stops", stops, "pre-rendered robot poses")->check(CLI::Range(1, 65));
  app.add_option("--worker-threads", worker_threads, "spawned server's worker threads (0: one per core)");
  app.add_option("--server-arg", server_args, "extra flag for the spawned server (repeatable), e.g. --server-arg=--io-batch-window-us=0")
      ->allow_extra_args(false);
  app.add_flag("!--no-upload", upload, "do not upload the map (it is already on the server)");
  app.add_option("--encoding", encoding, "crop encoding: png or zstd (GRAY8_SUB_ZSTD)")
      ->check(CLI::IsMember({"png", "zstd"}));
  app.add_option("--late-ms", late_ms, "answers slower than this are counted and placed in time (the p99 target)")
      ->check(CLI::Range(0.1, 10000.0));
  app.add_option("--latency-csv", latency_csv, "write sent_ms,latency_us of every measured answer to this file");
  CLI11_PARSE(app, argc, argv);

  // 1000+ sockets need more than the usual 1024 descriptors (the child inherits it).
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0) {
    limit.rlim_cur = limit.rlim_max;
    setrlimit(RLIMIT_NOFILE, &limit);
  }

  const auto prepare_start = Clock::now();
  Expected<PreparedScene> scene = prepare_scene(
      stops, 1, encoding == "png" ? v1::IMAGE_ENCODING_PNG : v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD);
  if (!scene) {
    std::cerr << "vlp-loadgen: " << scene.error().message << "\n";
    return 1;
  }
  std::printf("scene: %zu stops, %zu LEDs, %dx%d sensor, %zu %s bytes per frame, rendered in %.1f s\n",
              scene->stops.size(), scene->map.leds.size(), scene->camera.width_px, scene->camera.height_px,
              scene->crop_bytes, encoding.c_str(), std::chrono::duration<double>(Clock::now() - prepare_start).count());

  // TLS unless --plain: the robots and the admin calls verify the server
  // as the SDK and vlp-admin do, so the figures include what TLS costs.
  if (!plain && !certificates.empty()) {
    if (tls.ca_file.empty()) tls.ca_file = certificates + "/ca.pem";
    server_args.insert(server_args.begin(), {"--tls-certificate-file", certificates + "/server.pem",
                                             "--tls-private-key-file", certificates + "/server.key"});
  }
  if (plain) server_args.insert(server_args.begin(), {"--transport", "plain"});
  if (!plain && tls.ca_file.empty()) {
    std::cerr << "vlp-loadgen: TLS needs --certificates DIR (scripts/make-test-certificates.sh DIR) or --ca-file; "
                 "or --plain for plain TCP\n";
    return 2;
  }
  std::shared_ptr<transport::TlsContext> tls_context;
  if (!plain) {
    Expected<std::shared_ptr<transport::TlsContext>> made = transport::make_client_context(tls, transport::ClientSettingNames{"--ca-file", "", ""});
    if (!made) {
      std::cerr << "vlp-loadgen: " << made.error().message << "\n";
      return 2;
    }
    tls_context = std::move(*made);
  }

  std::optional<SpawnedServer> spawned;
  std::string bootstrap_token;  // set when spawning
  std::string feed_credential;  // read-only, made when spawning with --feed-subscribers
  if (spawn) {
    const auto connections = static_cast<std::uint32_t>(robots + idle_connections + 100);
    // A fresh bootstrap token; the credentials are made from it below, as an operator would.
    bootstrap_token = random_token();
    Expected<SpawnedServer> started = SpawnedServer::start(server_binary, bootstrap_token, connections, worker_threads,
                                                           server_args, /*http=*/feed_subscribers > 0);
    if (!started) {
      std::cerr << "vlp-loadgen: " << started.error().message << "\n";
      return 1;
    }
    spawned.emplace(std::move(*started));
    server = "127.0.0.1:" + std::to_string(spawned->port());
    server_pid = spawned->pid();
  }
  const auto colon = server.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "vlp-loadgen: --server must be HOST:PORT\n";
    return 2;
  }
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(server.substr(0, colon), ec);
  if (ec) {
    std::cerr << "vlp-loadgen: bad server address " << server << "\n";
    return 2;
  }
  const tcp::endpoint endpoint(address, static_cast<std::uint16_t>(std::stoul(server.substr(colon + 1))));
  const std::string server_name = tls.server_name.empty() ? server.substr(0, colon) : tls.server_name;
  admin::AdminClientOptions admin_server;
  admin_server.endpoint = admin::Endpoint{server.substr(0, colon), endpoint.port()};
  admin_server.plaintext = plain;
  admin_server.tls = tls;
  admin_server.timeout = std::chrono::seconds(30);
  if (!bootstrap_token.empty()) {
    Expected<std::string> operator_credential =
        make_credential(admin_server, bootstrap_token, "server-admin", "", "loadgen-admin");
    Expected<std::string> robot_credential =
        operator_credential
            ? make_credential(admin_server, bootstrap_token, "robot", scene->map.building, "loadgen-robots")
            : operator_credential;
    if (!operator_credential || !robot_credential) {
      std::cerr << "vlp-loadgen: "
                << (operator_credential ? robot_credential.error().message : operator_credential.error().message)
                << "\n";
      return 1;
    }
    admin_token = *operator_credential;
    credentials = *robot_credential;
    if (feed_subscribers > 0) {
      Expected<std::string> reader = make_credential(admin_server, bootstrap_token, "read-only", "", "loadgen-feed");
      if (!reader) {
        std::cerr << "vlp-loadgen: " << reader.error().message << "\n";
        return 1;
      }
      feed_credential = *reader;
    }
  }
  if (feed_subscribers > 0 && (!spawned || feed_credential.empty())) {
    std::cerr << "vlp-loadgen: --feed-subscribers needs --spawn-server\n";
    return 2;
  }
  if (upload) {
    if (Status s = upload_map(admin_server, admin_token, scene->map); !s.ok()) {
      std::cerr << "vlp-loadgen: " << s.error().message << "\n";
      return 1;
    }
  }

  asio::io_context io(1);
  LoadStats stats;
  RobotSettings settings;
  settings.server = endpoint;
  settings.tls = tls_context;
  settings.server_name = server_name;
  settings.building = scene->map.building;
  settings.credentials = credentials;
  settings.rate_hz = rate_hz;
  settings.yaw_hz = yaw_hz;
  settings.sample_hold = std::chrono::nanoseconds(static_cast<std::int64_t>(sample_hold_ms * 1e6));
  // A frame leaves the robot once it is read out (every row exposed) and
  // cropped: the readout time plus on-robot processing.
  constexpr double kOnRobotProcessingS = 0.002;
  const double readout_s = scene->camera.row_mid_exposure_s(scene->camera.height_px) + 0.5 * scene->camera.exposure_s;
  settings.frame_age = std::chrono::nanoseconds(static_cast<std::int64_t>((readout_s + kOnRobotProcessingS) * 1e9));
  const auto start = Clock::now();
  settings.stop_at = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(warmup_s + duration_s));
  RobotSettings idle_settings = settings;
  idle_settings.idle = true;
  for (int i = 0; i < robots; ++i) {
    asio::co_spawn(io, run_robot(i, *scene, settings, stats), [](std::exception_ptr) {});
  }
  FeedStats feed_stats;
  for (int i = 0; i < feed_subscribers; ++i) {
    const tcp::endpoint http(address, spawned->http_port());
    asio::co_spawn(io, run_feed_subscriber(http, scene->map.building, feed_credential, settings.stop_at, feed_stats),
                   [](std::exception_ptr) {});
  }
  for (int i = 0; i < idle_connections; ++i) {
    asio::co_spawn(io, run_robot(robots + i, *scene, idle_settings, stats), [](std::exception_ptr) {});
  }

  // Measurement window: after the warm-up, until the robots stop.
  std::optional<ProcessSample> server_before, server_after;
  std::optional<ProcessSample> self_before, self_after;
  std::uint64_t answers_before = 0;
  std::uint64_t answers_at_end = 0;  // the robots' drain after it is not measured
  Clock::time_point window_start;
  asio::steady_timer window(io);
  window.expires_at(start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(warmup_s)));
  window.async_wait([&](const boost::system::error_code&) {
    stats.recording = true;
    feed_stats.recording = true;
    window_start = Clock::now();
    stats.epoch = window_start;
    answers_before = stats.positions_vlp + stats.positions_odom + stats.no_fixes;
    if (server_pid > 0) {
      if (auto s = sample_process(server_pid)) server_before = *s;
    }
    if (auto s = sample_process(getpid())) self_before = *s;
    window.expires_at(settings.stop_at);
    window.async_wait([&](const boost::system::error_code&) {
      stats.recording = false;
      feed_stats.recording = false;
      answers_at_end = stats.positions_vlp + stats.positions_odom + stats.no_fixes;
      if (server_pid > 0) {
        if (auto s = sample_process(server_pid)) server_after = *s;
      }
      if (auto s = sample_process(getpid())) self_after = *s;
    });
  });
  io.run();
  const double window_s = std::max(1e-9, duration_s);
  const std::uint64_t answers = answers_at_end - answers_before;

  std::vector<std::uint32_t> sorted = stats.latencies_us;
  std::sort(sorted.begin(), sorted.end());
  std::printf(
      "robots: %d streaming (%llu connected, %llu failed), %d idle; %.0f Hz frames, %.0f Hz yaw (held up to %.0f ms "
      "for the next frame), %.0f s measured\n",
      robots, static_cast<unsigned long long>(stats.robots_connected), static_cast<unsigned long long>(stats.connect_failures),
      idle_connections, rate_hz, yaw_hz, sample_hold_ms, duration_s);
  std::printf("frames sent %llu; answers: %llu vlp, %llu odom, %llu no-fix; dropped %llu; other errors %llu\n",
              static_cast<unsigned long long>(stats.frames_sent), static_cast<unsigned long long>(stats.positions_vlp),
              static_cast<unsigned long long>(stats.positions_odom), static_cast<unsigned long long>(stats.no_fixes),
              static_cast<unsigned long long>(stats.dropped), static_cast<unsigned long long>(stats.errors));
  // Warm-up included, like the line above: sent = answered + dropped + this.
  std::printf("frames neither answered nor dropped: %llu\n", static_cast<unsigned long long>(stats.unanswered));
  std::printf("answers per second %.0f (expected %.0f); max VLP position error %.3f m\n",
              static_cast<double>(answers) / window_s, robots * rate_hz, stats.max_position_error_m);
  std::printf("latency frame->answer: p50 %.2f ms, p99 %.2f ms, max %.2f ms (%zu samples)\n",
              percentile_ms(sorted, 0.5), percentile_ms(sorted, 0.99), sorted.empty() ? 0.0 : sorted.back() * 1e-3,
              sorted.size());
  std::vector<std::uint32_t> server_sorted = stats.server_latencies_us;
  std::sort(server_sorted.begin(), server_sorted.end());
  std::printf("  of which in the server (frame read -> answer queued): p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
              percentile_ms(server_sorted, 0.5), percentile_ms(server_sorted, 0.99),
              server_sorted.empty() ? 0.0 : server_sorted.back() * 1e-3);
  print_late_answers(stats, late_ms);
  if (feed_subscribers > 0) {
    std::sort(feed_stats.delays_us.begin(), feed_stats.delays_us.end());
    std::printf("feed: %llu of %d subscribed, %.0f messages/s (%.0f positions/s) to all; position answered -> "
                "subscriber read: p50 %.2f ms, p99 %.2f ms, max %.2f ms (%zu samples); failures %llu%s%s\n",
                static_cast<unsigned long long>(feed_stats.subscribed), feed_subscribers,
                static_cast<double>(feed_stats.messages) / window_s, static_cast<double>(feed_stats.positions) / window_s,
                percentile_ms(feed_stats.delays_us, 0.5), percentile_ms(feed_stats.delays_us, 0.99),
                feed_stats.delays_us.empty() ? 0.0 : feed_stats.delays_us.back() * 1e-3, feed_stats.delays_us.size(),
                static_cast<unsigned long long>(feed_stats.failures), feed_stats.last_failure.empty() ? "" : ": ",
                feed_stats.last_failure.c_str());
  }
  if (!latency_csv.empty() && !write_latency_csv(stats, latency_csv)) {
    std::fprintf(stderr, "vlp-loadgen: cannot write %s\n", latency_csv.c_str());
    if (spawned) spawned->stop();
    return 1;
  }
  if (server_before && server_after) {
    std::printf("server pid %d: CPU %.0f%% of one core, RSS %.1f MB (peak %.1f MB)\n", server_pid,
                100.0 * (server_after->cpu_s - server_before->cpu_s) / window_s, server_after->rss_kib / 1024.0,
                server_after->peak_rss_kib / 1024.0);
  }
  if (self_before && self_after) {
    std::printf("loadgen: CPU %.0f%% of one core, RSS %.1f MB\n",
                100.0 * (self_after->cpu_s - self_before->cpu_s) / window_s, self_after->rss_kib / 1024.0);
  }
  if (spawned) spawned->stop();
  return stats.dropped == 0 && stats.unanswered == 0 && stats.connect_failures == 0 ? 0 : 3;
}
