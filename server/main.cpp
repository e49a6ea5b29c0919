// vlp-server: positions robots from ceiling-LED crops and yaw (docs/server.md).
//
//   vlp-server --config /etc/vlp/vlp-server.json [--port 0] [--data-dir DIR] ...
//
// Flags override the file. Prints "listening on HOST:PORT" (and, with the
// HTTP side on, "http on HOST:PORT" and the former "metrics on HOST:PORT")
// to stdout once bound, so scripts and tests can find a port 0 server.
// Under systemd (Type=notify, deploy/vlp-server.service) it reports
// READY=1, its status, STOPPING=1 and watchdog pings (server/
// systemd_notifier.h), and logs to the journal with the session and robot
// as fields (server/log_target.h).
// Exit codes: 0 after a clean shutdown, 2 bad configuration (including a
// max_connections the descriptor limit cannot hold, and TLS files that are
// missing, unreadable or do not match, and an MQTT password or CA file
// that cannot be read), 3 the map store
// cannot be opened, 4 a port cannot be bound.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "server/build_info.h"
#include "server/descriptor_budget.h"
#include "server/log_target.h"
#include "server/mqtt_publisher.h"
#include "server/server.h"
#include "server/server_config.h"
#include "server/store_credential_source.h"
#include "server/store_map_source.h"
#include "server/systemd_notifier.h"
#include "storage/map_store.h"
#include "transport/tls_context.h"

namespace {

constexpr int kExitConfig = 2;
constexpr int kExitStore = 3;
constexpr int kExitBind = 4;

}  // namespace

int main(int argc, char** argv) {
  using vlp::server::ServerConfig;
  CLI::App app{"vlp-server: visible-light positioning for indoor robots"};
  std::string config_path;
  ServerConfig flags;
  std::string sync_policy;
  std::string transport_text;
  app.add_option("-c,--config", config_path, "JSON configuration file (deploy/vlp-server.json)");
  auto* listen = app.add_option("--listen", flags.listen_address, "address to listen on");
  auto* port = app.add_option("-p,--port", flags.port, "TCP port for robots and admin tools (0: ephemeral)");
  auto* data_dir = app.add_option("--data-dir", flags.data_dir, "folder of the map database (maps.db)");
  auto* database = app.add_option("--database", flags.database_path, "map database file (overrides --data-dir)");
  // --metrics-port and --metrics-address: the former names, from when the
  // HTTP side served /metrics alone.
  auto* http_port = app.add_option("--http-port,--metrics-port", flags.http_port,
                                   "HTTP port: /metrics, /healthz, /readyz, /api/v1 (0: ephemeral)");
  auto* http_address = app.add_option("--http-address,--metrics-address", flags.http_address, "HTTP listen address");
  auto* http_timeout = app.add_option("--http-request-timeout-ms", flags.http_request_timeout_ms,
                                      "an HTTP request must arrive whole within this");
  auto* feed_rate = app.add_option("--feed-rate-hz", flags.feed_rate_hz,
                                   "the live feed sends each robot's position at most this often (0.1..100)");
  auto* web_root = app.add_option("--web-root", flags.web_root,
                                  "folder of the web map's files, served under /map/ (default: beside the executable)");
  auto* transport = app.add_option("--transport", transport_text,
                                   "tls (the default: needs --tls-certificate-file and --tls-private-key-file) or "
                                   "plain (unencrypted; only on a network you trust, logged at start)");
  auto* tls_certificate = app.add_option("--tls-certificate-file", flags.tls.certificate_file,
                                         "PEM: the server's certificate (and intermediates)");
  auto* tls_key = app.add_option("--tls-private-key-file", flags.tls.private_key_file, "PEM: its private key");
  auto* tls_client_ca = app.add_option("--tls-client-ca-file", flags.tls.client_ca_file,
                                       "PEM: CA(s) that client certificates must chain to (asks clients for one)");
  auto* tls_require = app.add_flag("--tls-require-client-certificate", flags.tls.require_client_certificate,
                                   "refuse clients without a valid certificate (needs --tls-client-ca-file)");
  auto* robot_token = app.add_option("--robot-token", flags.robot_token, "token robots present in Hello")
                          ->envname("VLP_ROBOT_TOKEN");
  auto* admin_token = app.add_option("--admin-token", flags.admin_token, "token admin tools present")
                          ->envname("VLP_ADMIN_TOKEN");
  auto* test_tokens = app.add_flag("--allow-test-tokens", flags.allow_test_tokens,
                                   "accept short and placeholder tokens (tests only; logged loudly)");
  auto* max_connections = app.add_option("--max-connections", flags.max_connections, "connection cap");
  auto* workers = app.add_option("--worker-threads", flags.worker_threads, "decode/solve threads (0: one per core)");
  auto* admin_threads = app.add_option("--admin-threads", flags.admin_threads,
                                       "admin and survey threads (map uploads, survey decoding and solving)");
  auto* survey_budget = app.add_option("--survey-memory-budget-bytes", flags.survey_memory_budget_bytes,
                                       "memory all surveys together may hold");
  auto* survey_max = app.add_option("--survey-max-bytes", flags.survey_max_bytes, "memory one survey may hold");
  auto* survey_idle = app.add_option("--survey-idle-timeout-s", flags.survey_idle_timeout_s,
                                     "close a survey (and drop its checkpoint) after this long without input");
  auto* io_batch = app.add_option("--io-batch-window-us", flags.io_batch_window_us,
                                  "I/O thread's wait after a busy pass, so one wake-up serves many writes (0: off)");
  auto* policy = app.add_option("--sync-policy", sync_policy, "default sync policy: filter, latest, interpolate");
  auto* idle = app.add_option("--idle-timeout-ms", flags.limits.idle_timeout_ms, "close silent connections after");
  auto* in_flight = app.add_option("--max-frames-in-flight", flags.limits.max_frames_in_flight,
                                   "queued frames per robot before the oldest is dropped");
  auto* message_bytes = app.add_option("--max-message-bytes", flags.limits.max_message_bytes, "message size limit");
  auto* crop_pixels = app.add_option("--max-crop-pixels", flags.limits.max_crop_pixels, "pixels per crop limit");
  auto* crops = app.add_option("--max-crops-per-frame", flags.limits.max_crops_per_frame, "crops per frame limit");
  auto* poll = app.add_option("--map-poll-ms", flags.map_poll_interval_ms, "map store check interval");
  auto* grace = app.add_option("--shutdown-grace-ms", flags.shutdown_grace_ms, "time to answer in-flight frames");
  auto* handshake = app.add_option("--handshake-timeout-ms", flags.handshake_timeout_ms,
                                   "close connections without an accepted credential after");
  auto* message_timeout = app.add_option("--message-timeout-ms", flags.message_timeout_ms,
                                         "a message must arrive whole within this of its first byte");
  auto* hint_radius = app.add_option("--hint-radius-mm", flags.hint_radius_mm,
                                     "identify LEDs only this near the last fix (0: off)");
  auto* hint_age = app.add_option("--hint-max-age-ms", flags.hint_max_age_ms, "oldest fix that still gives a hint");
  auto* level = app.add_option("--log-level", flags.log_level, "trace, debug, info, warn, error, critical, off");
  auto* log_target = app.add_option("--log-target", flags.log_target,
                                    "auto (the journal when systemd connected stderr to it), stderr, journal");
  app.set_version_flag("--version", std::string("vlp-server ") + vlp::server::build_version() + " (" +
                                         vlp::server::build_git_describe() + ")");
  CLI11_PARSE(app, argc, argv);

  ServerConfig config;
  if (!config_path.empty()) {
    vlp::Expected<ServerConfig> loaded = vlp::server::load_server_config_file(config_path);
    if (!loaded) {
      std::cerr << "vlp-server: " << loaded.error().message << "\n";
      return kExitConfig;
    }
    config = std::move(*loaded);
  }
  // Flags given on the command line win over the file.
  const auto given = [](const CLI::Option* o) { return o->count() > 0 || !o->empty(); };
  if (given(listen)) config.listen_address = flags.listen_address;
  if (given(port)) config.port = flags.port;
  if (given(data_dir)) config.data_dir = flags.data_dir;
  if (given(database)) config.database_path = flags.database_path;
  if (given(http_port)) {
    config.http_port = flags.http_port;
    config.http_enabled = true;
  }
  if (given(http_address)) config.http_address = flags.http_address;
  if (given(http_timeout)) config.http_request_timeout_ms = flags.http_request_timeout_ms;
  if (given(feed_rate)) config.feed_rate_hz = flags.feed_rate_hz;
  if (given(web_root)) config.web_root = flags.web_root;
  if (given(transport)) {
    const std::optional<vlp::transport::Kind> kind = vlp::transport::parse_kind(transport_text);
    if (!kind) {
      std::cerr << "vlp-server: --transport is '" << transport_text << "', must be tls or plain\n";
      return kExitConfig;
    }
    config.transport = *kind;
  }
  if (given(tls_certificate)) config.tls.certificate_file = flags.tls.certificate_file;
  if (given(tls_key)) config.tls.private_key_file = flags.tls.private_key_file;
  if (given(tls_client_ca)) config.tls.client_ca_file = flags.tls.client_ca_file;
  if (tls_require->count() > 0) config.tls.require_client_certificate = true;
  if (given(robot_token)) config.robot_token = flags.robot_token;
  if (given(admin_token)) config.admin_token = flags.admin_token;
  if (test_tokens->count() > 0) config.allow_test_tokens = true;
  if (given(max_connections)) config.max_connections = flags.max_connections;
  if (given(workers)) config.worker_threads = flags.worker_threads;
  if (given(admin_threads)) config.admin_threads = flags.admin_threads;
  if (given(survey_budget)) config.survey_memory_budget_bytes = flags.survey_memory_budget_bytes;
  if (given(survey_max)) config.survey_max_bytes = flags.survey_max_bytes;
  if (given(survey_idle)) config.survey_idle_timeout_s = flags.survey_idle_timeout_s;
  if (given(io_batch)) config.io_batch_window_us = flags.io_batch_window_us;
  if (given(idle)) config.limits.idle_timeout_ms = flags.limits.idle_timeout_ms;
  if (given(in_flight)) config.limits.max_frames_in_flight = flags.limits.max_frames_in_flight;
  if (given(message_bytes)) config.limits.max_message_bytes = flags.limits.max_message_bytes;
  if (given(crop_pixels)) config.limits.max_crop_pixels = flags.limits.max_crop_pixels;
  if (given(crops)) config.limits.max_crops_per_frame = flags.limits.max_crops_per_frame;
  if (given(poll)) config.map_poll_interval_ms = flags.map_poll_interval_ms;
  if (given(grace)) config.shutdown_grace_ms = flags.shutdown_grace_ms;
  if (given(handshake)) config.handshake_timeout_ms = flags.handshake_timeout_ms;
  if (given(message_timeout)) config.message_timeout_ms = flags.message_timeout_ms;
  if (given(hint_radius)) config.hint_radius_mm = flags.hint_radius_mm;
  if (given(hint_age)) config.hint_max_age_ms = flags.hint_max_age_ms;
  if (given(level)) config.log_level = flags.log_level;
  if (given(log_target)) config.log_target = flags.log_target;
  if (given(policy)) {
    vlp::Expected<vlp::SyncPolicy> parsed = vlp::parse_sync_policy(sync_policy);
    if (!parsed) {
      std::cerr << "vlp-server: --sync-policy: " << parsed.error().message << "\n";
      return kExitConfig;
    }
    config.default_sync_policy = *parsed;
  }
  if (vlp::Status s = vlp::server::validate(config); !s.ok()) {
    std::cerr << "vlp-server: " << s.error().message << "\n";
    return kExitConfig;
  }
  // The certificate, key and client CA are read here too, so that a file
  // that is missing, unreadable or not the key's certificate is a
  // configuration error (exit 2) before the store is opened; Server::start
  // reads them again for library users.
  if (config.transport == vlp::transport::Kind::kTls) {
    if (auto context = vlp::transport::make_server_context(config.tls); !context) {
      std::cerr << "vlp-server: " << context.error().message << "\n";
      return kExitConfig;
    }
  }
  if (config.mqtt.enabled) {
    if (vlp::Status s = vlp::server::check_mqtt_files(config.mqtt); !s.ok()) {
      std::cerr << "vlp-server: " << s.error().message << "\n";
      return kExitConfig;
    }
  }

  // Logs go to stderr or the journal; stdout carries only the "listening
  // on" lines.
  spdlog::set_default_logger(
      vlp::server::make_server_logger("vlp-server", vlp::server::resolve_log_target(config.log_target)));
  spdlog::set_level(spdlog::level::from_str(config.log_level));

  // A server may raise its own soft descriptor limit to the hard one
  // (systemd's LimitNOFILE sets both); Server::start then checks that
  // max_connections fits (server/descriptor_budget.h).
  if (vlp::Expected<std::uint64_t> descriptors = vlp::server::raise_descriptor_soft_limit(); !descriptors) {
    spdlog::warn("{}", descriptors.error().message);
  } else if (vlp::Status s = vlp::server::check_descriptor_budget(config.max_connections, *descriptors); !s.ok()) {
    std::cerr << "vlp-server: " << s.error().message << "\n";
    return kExitConfig;
  }

  const std::filesystem::path database_file = config.effective_database_path();
  std::error_code ec;
  if (database_file.has_parent_path()) std::filesystem::create_directories(database_file.parent_path(), ec);
  vlp::Expected<std::unique_ptr<vlp::storage::MapStore>> store = vlp::storage::MapStore::open(database_file);
  if (!store) {
    std::cerr << "vlp-server: " << store.error().message << "\n";
    return kExitStore;
  }
  spdlog::info("map store {}", database_file.string());

  // One store for maps and credentials.
  std::shared_ptr<vlp::storage::MapStore> shared_store = std::move(*store);
  // Declared before the server, which calls its hooks until it is destroyed.
  vlp::server::SystemdNotifier notifier = vlp::server::SystemdNotifier::from_environment();
  vlp::server::Server server(config, std::make_shared<vlp::server::StoreMapSource>(shared_store),
                             std::make_shared<vlp::server::StoreCredentialSource>(shared_store));
  server.set_supervisor_hooks(notifier.hooks());
  server.stop_on_signals();
  if (vlp::Status s = server.start(); !s.ok()) {
    std::cerr << "vlp-server: " << s.error().message << "\n";
    return kExitBind;
  }
  std::printf("listening on %s:%u\n", config.listen_address.c_str(), static_cast<unsigned>(server.port()));
  if (config.http_enabled) {
    const auto bound = static_cast<unsigned>(server.http_port());
    std::printf("http on %s:%u\n", config.http_address.c_str(), bound);
    std::printf("metrics on %s:%u\n", config.http_address.c_str(), bound);  // the former line, for older scripts
  }
  std::fflush(stdout);
  std::string listening = "listening on " + config.listen_address + ":" + std::to_string(server.port());
  if (config.http_enabled) listening += ", http on " + config.http_address + ":" + std::to_string(server.http_port());
  notifier.ready(listening);
  server.wait();
  return 0;
}
