#pragma once
// vlp-server's configuration: a JSON file (deploy/vlp-server.json), then
// command-line flags on top (main.cpp). Every limit has a hard ceiling here
// so a typo in a file cannot make the server allocate without bound.
//
// Thread safety: a plain value, copied into the server at start.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"
#include "core/robot_localizer.h"
#include "core/yaw_synchronizer.h"
#include "server/mqtt_settings.h"
#include "transport/kind.h"
#include "transport/tls_settings.h"

namespace vlp::server {

// Ceilings of the configurable limits (the defaults are well below).
inline constexpr std::uint32_t kMaxConfigurableCropPixels = 1u << 20;  // = core's kMaxCropPixels
inline constexpr std::uint32_t kMaxConfigurableCropsPerFrame = 64;
inline constexpr std::uint32_t kMaxConfigurableFramesInFlight = 256;
inline constexpr std::uint32_t kMaxConfigurableConnections = 100000;
inline constexpr std::uint32_t kMaxWorkerThreads = 256;
inline constexpr std::size_t kMaxTokenBytes = 1024;
inline constexpr std::size_t kMaxConfigFileBytes = 1u << 20;
inline constexpr std::uint32_t kMaxAdminThreads = 64;
inline constexpr std::uint64_t kMaxConfigurableSurveyBytes = 64ull << 30;
// A day: a survey driven in the morning can be finished in the evening.
inline constexpr std::uint32_t kDefaultSurveyIdleTimeoutS = 86'400;
inline constexpr std::uint32_t kMaxSurveyIdleTimeoutS = 30 * 86'400;

// What one session may send; HelloReply tells the robot these.
struct SessionLimits {
  std::uint32_t max_message_bytes = 4u << 20;  // proto::kDefaultMaxBodyBytes
  std::uint32_t max_crop_pixels = 256u * 256u;
  std::uint32_t max_crops_per_frame = 16;
  // Frames received but not yet being processed; beyond it the oldest is dropped.
  std::uint32_t max_frames_in_flight = 8;
  std::uint32_t idle_timeout_ms = 30000;
};

// How wrong credentials slow down (server/credential_throttle.h).
struct CredentialThrottleLimits {
  // Before the reply to a first wrong credential; doubled per failure since.
  std::uint32_t first_delay_ms = 250;
  std::uint32_t max_delay_ms = 4000;
  // From this many failures of one source address (not yet forgotten) on,
  // its credentials are refused without being checked.
  std::uint32_t max_failures_per_address = 16;
  // An address's failure count forgets one failure per this.
  std::uint32_t forget_interval_ms = 10000;
};

struct ServerConfig {
  std::string listen_address = "0.0.0.0";
  std::uint16_t port = 7700;  // 0 = ephemeral; the chosen port is printed
  // How robots and admin tools connect (docs/server.md "TLS"): TLS 1.3 with
  // tls's certificate and key unless plain TCP is chosen explicitly (JSON
  // "transport": "plain", --transport plain), which is logged loudly at
  // start. There is no silent default: TLS without a certificate refuses to
  // start, saying how to make one or how to choose plain.
  transport::Kind transport = transport::Kind::kTls;
  transport::TlsServerSettings tls;
  // The SQLite map database; empty means <data_dir>/maps.db.
  std::string data_dir = "/var/lib/vlp";
  std::string database_path;
  // The HTTP side (docs/server.md "HTTP"): /metrics, /healthz, /readyz and
  // the read-only JSON API, on a listener of its own. Off unless a port is
  // given (JSON http_port, or its former name metrics_port; 0 = ephemeral).
  bool http_enabled = false;
  std::uint16_t http_port = 0;
  std::string http_address = "127.0.0.1";
  // A request (line, headers, body) must arrive whole within this of the
  // server starting to wait for it; also the keep-alive idle time.
  std::uint32_t http_request_timeout_ms = 5000;
  // The live feed sends each robot's position at most this often
  // (position_feed.h); kMinFeedRateHz..kMaxFeedRateHz.
  double feed_rate_hz = 10.0;
  // Positions to an MQTT broker (JSON "mqtt"; docs/server.md "MQTT"); off
  // unless mqtt.enabled.
  MqttSettings mqtt;
  // The web map's files (web_files.h), served under /map/ of the HTTP side.
  // Empty: the installed /usr/share/vlp-server/web or the build tree's
  // build/web, found beside the executable (default_web_root); the page is
  // off if neither is there. A folder named here must hold an index.html.
  std::string web_root;
  // Robots and operators present credentials kept in the store (made with
  // `vlp-admin credentials make`; server/credential_authenticator.h). The
  // bootstrap admin_token may only make, list and revoke them; it may not
  // be empty. robot_token is the legacy shared robot token: if set, any
  // robot that presents it may open any session in any building (warned at
  // start); empty (the default) turns it off. Both must be at least
  // auth::kMinConfiguredTokenChars long and no placeholder
  // (auth/token_strength.h) unless allow_test_tokens says this is a test.
  std::string robot_token;
  std::string admin_token;
  bool allow_test_tokens = false;
  SessionLimits limits;
  std::uint32_t max_connections = 2000;
  // 0 = one per core.
  std::uint32_t worker_threads = 0;
  // Admin requests and survey work (survey frames' decoding, the survey
  // solver, map uploads, survey checkpoints) run on a pool of their own, so
  // that a map being solved or stored never takes a positioning worker.
  std::uint32_t admin_threads = 2;
  // One memory budget for every survey the server holds, and a cap per
  // survey (server/survey_budget.h); input beyond either is SURVEY_FULL.
  std::uint64_t survey_memory_budget_bytes = 1ull << 30;  // 1 GiB
  std::uint64_t survey_max_bytes = 256ull << 20;          // 256 MiB: ~2.4 million lights
  // A survey without input for this long is closed and its checkpoint
  // dropped, so that no survey holds a building, a slot and memory forever.
  std::uint32_t survey_idle_timeout_s = kDefaultSurveyIdleTimeoutS;
  // After a pass over ready I/O, the I/O thread waits this long before it
  // looks again, so one wake-up serves many robots' writes (server/
  // io_loop.h); 0 wakes it for every write. Adds up to this to an answer.
  std::uint32_t io_batch_window_us = 1000;
  SyncPolicy default_sync_policy = SyncPolicy::kInterpolate;
  // Identification near the robot's last VLP fix: only LEDs within
  // hint_radius_mm of it are candidates, which tells apart LEDs that reuse a
  // frequency (map validation keeps those 6 m apart, core/led_map.h: a
  // camera footprint of ~2 m plus 1 m of travel stays inside 3 m and clear
  // of the twin). A fix older than hint_max_age_ms gives no hint; 0 mm
  // turns the hint off.
  std::uint32_t hint_radius_mm = static_cast<std::uint32_t>(kDefaultHintRadiusM * 1000.0);
  std::uint32_t hint_max_age_ms = static_cast<std::uint32_t>(kDefaultHintMaxAgeNs / 1'000'000);
  // How often the map store is checked for changes written by other processes.
  std::uint32_t map_poll_interval_ms = 1000;
  // At shutdown, how long in-flight frames get to be answered.
  std::uint32_t shutdown_grace_ms = 2000;
  // A connection must present an accepted credential (in a Hello or an
  // AdminRequest) within this of being accepted.
  std::uint32_t handshake_timeout_ms = 5000;
  // A message, header and body, must arrive whole within this of its first
  // byte (server/read_deadlines.h). JSON also takes its former name,
  // "body_timeout_ms".
  std::uint32_t message_timeout_ms = 10000;
  CredentialThrottleLimits credential_throttle;
  std::string log_level = "info";
  // "auto" (the journal when systemd connected stderr to it), "stderr" or
  // "journal" (server/log_target.h).
  std::string log_target = "auto";

  std::string effective_database_path() const;
};

// Every field within its ceiling; names the field and the value. Tokens
// that are empty (admin_token), short or placeholders are refused unless
// allow_test_tokens.
Status validate(const ServerConfig& config);

// The warning a plain-TCP server logs at start ("PLAIN TCP: ..."); empty
// for TLS.
std::string transport_warning(const ServerConfig& config);

// What the server says loudly at start about its tokens: test tokens
// allowed, the legacy shared robot token in use. Empty if nothing.
std::vector<std::string> token_warnings(const ServerConfig& config);

// Parses JSON text into `base` (fields not in the text keep base's values).
// Unknown keys are errors: a misspelt limit must not silently fall back.
Expected<ServerConfig> parse_server_config_json(std::string_view json_text, ServerConfig base = {});

// Reads and parses a file (at most kMaxConfigFileBytes).
Expected<ServerConfig> load_server_config_file(const std::string& path, ServerConfig base = {});

}  // namespace vlp::server
