#include "server/server_config.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "auth/token_strength.h"
#include "server/position_feed.h"
#include "proto/framing.h"
#include "server/io_loop.h"
#include "server/mqtt_topic.h"

namespace vlp::server {
namespace {

using nlohmann::json;

Error invalid(const std::string& field, const std::string& why) {
  return make_error(ErrorCode::kInvalidArgument, "config field '" + field + "' " + why);
}

Status check_range(const std::string& field, std::uint64_t value, std::uint64_t min, std::uint64_t max) {
  if (value < min || value > max) {
    return invalid(field, "is " + std::to_string(value) + ", must be in [" + std::to_string(min) + ", " +
                              std::to_string(max) + "]");
  }
  return Status::Ok();
}

// Reads an unsigned integer field that must fit T.
template <typename T>
Status read_unsigned(const json& object, const char* key, const std::string& path, T& out) {
  if (!object.contains(key)) return Status::Ok();
  const json& value = object.at(key);
  if (!value.is_number_unsigned() && !(value.is_number_integer() && value.get<std::int64_t>() >= 0)) {
    return invalid(path + key, "must be a non-negative integer, got " + value.dump());
  }
  const auto wide = value.get<std::uint64_t>();
  if (wide > std::numeric_limits<T>::max()) {
    return invalid(path + key, "is " + std::to_string(wide) + ", above " +
                                   std::to_string(std::numeric_limits<T>::max()));
  }
  out = static_cast<T>(wide);
  return Status::Ok();
}

Status read_number(const json& object, const char* key, const std::string& path, double& out) {
  if (!object.contains(key)) return Status::Ok();
  const json& value = object.at(key);
  if (!value.is_number()) return invalid(path + key, "must be a number, got " + value.dump());
  out = value.get<double>();
  return Status::Ok();
}

Status read_bool(const json& object, const char* key, const std::string& path, bool& out) {
  if (!object.contains(key)) return Status::Ok();
  const json& value = object.at(key);
  if (!value.is_boolean()) return invalid(path + key, "must be true or false, got " + value.dump());
  out = value.get<bool>();
  return Status::Ok();
}

Status read_string(const json& object, const char* key, const std::string& path, std::string& out) {
  if (!object.contains(key)) return Status::Ok();
  const json& value = object.at(key);
  if (!value.is_string()) return invalid(path + key, "must be a string, got " + value.dump());
  out = value.get<std::string>();
  return Status::Ok();
}

Status reject_unknown_keys(const json& object, const std::set<std::string>& known, const std::string& path) {
  for (const auto& [key, value] : object.items()) {
    if (!known.contains(key)) return invalid(path + key, "is not a known setting");
  }
  return Status::Ok();
}

#define VLP_RETURN_IF_ERROR(expr)          \
  do {                                     \
    if (Status s_ = (expr); !s_.ok()) return s_.error(); \
  } while (false)

}  // namespace

std::string ServerConfig::effective_database_path() const {
  if (!database_path.empty()) return database_path;
  return (std::filesystem::path(data_dir) / "maps.db").string();
}

namespace {

Status validate_transport(const ServerConfig& config) {
  const transport::TlsServerSettings& tls = config.tls;
  const bool any_tls = !tls.certificate_file.empty() || !tls.private_key_file.empty() || !tls.client_ca_file.empty() ||
                       tls.require_client_certificate;
  if (config.transport == transport::Kind::kPlain) {
    if (any_tls) {
      return invalid("transport", "is \"plain\" but tls settings are given; choose one: remove the tls settings, or "
                                  "set transport to \"tls\"");
    }
    return Status::Ok();
  }
  if (tls.certificate_file.empty() || tls.private_key_file.empty()) {
    return invalid("tls", "has no certificate_file and private_key_file, and TLS is the transport unless plain TCP is "
                          "chosen explicitly. Make a certificate and key for the server's name (for a test: "
                          "scripts/make-test-certificates.sh DIR; for a deployment: from your CA) and set "
                          "tls.certificate_file and tls.private_key_file (--tls-certificate-file, "
                          "--tls-private-key-file), or, on a network you trust, set \"transport\": \"plain\" "
                          "(--transport plain)");
  }
  if (tls.require_client_certificate && tls.client_ca_file.empty()) {
    return invalid("tls.require_client_certificate", "needs tls.client_ca_file: the CA that client certificates "
                                                     "must chain to");
  }
  return Status::Ok();
}

Status validate_feed_rate(const char* field, double rate_hz) {
  // Written so that NaN fails too.
  if (!(rate_hz >= kMinFeedRateHz && rate_hz <= kMaxFeedRateHz)) {
    return invalid(field, "is " + std::to_string(rate_hz) + ", must be in [" + std::to_string(kMinFeedRateHz) + ", " +
                              std::to_string(kMaxFeedRateHz) + "]");
  }
  return Status::Ok();
}

bool printable_ascii(const std::string& s) {
  for (const unsigned char c : s) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

// Checked when off too: switching it on later must not reveal a mistake.
Status validate_mqtt(const MqttSettings& m) {
  if (m.host.empty() || m.host.size() > kMaxMqttHostBytes || !printable_ascii(m.host)) {
    return invalid("mqtt.host", "is \"" + m.host + "\", must be a host name or address of 1.." +
                                    std::to_string(kMaxMqttHostBytes) + " characters");
  }
  if (Status s = check_range("mqtt.port", m.port, 1, 65535); !s) return s;
  if (m.client_id.size() > kMaxMqttClientIdBytes || !printable_ascii(m.client_id)) {
    return invalid("mqtt.client_id", "must be at most " + std::to_string(kMaxMqttClientIdBytes) +
                                         " printable ASCII characters (empty: a random one)");
  }
  if (Status s = check_range("mqtt.qos", m.qos, 0, 1); !s) {
    return invalid("mqtt.qos", "is " + std::to_string(m.qos) + ", must be 0 (at most once) or 1 (at least once)");
  }
  if (Status s = validate_mqtt_topic_prefix(m.topic_prefix); !s) return s;
  if (Status s = check_range("mqtt.keepalive_s", m.keepalive_s, kMinMqttKeepaliveS, kMaxMqttKeepaliveS); !s) return s;
  if (Status s = validate_feed_rate("mqtt.rate_hz", m.rate_hz); !s) return s;
  if (Status s = check_range("mqtt.reconnect_max_s", m.reconnect_max_s, 1, kMaxMqttReconnectDelayS); !s) return s;
  if (m.username.size() > kMaxMqttUsernameBytes) {
    return invalid("mqtt.username", "is longer than " + std::to_string(kMaxMqttUsernameBytes) + " bytes");
  }
  if (!m.password_file.empty() && m.username.empty()) {
    return invalid("mqtt.password_file", "is given without mqtt.username");
  }
  return Status::Ok();
}

}  // namespace

Status validate(const ServerConfig& config) {
  if (config.listen_address.empty()) return invalid("listen_address", "is empty");
  if (Status s = validate_transport(config); !s) return s;
  if (config.database_path.empty() && config.data_dir.empty()) {
    return invalid("data_dir", "and database_path are both empty");
  }
  if (config.admin_token.empty()) {
    return invalid("admin_token", "is empty; set the bootstrap admin token (openssl rand -base64 32), with which "
                                  "credentials are made");
  }
  if (config.admin_token.size() > kMaxTokenBytes || config.robot_token.size() > kMaxTokenBytes) {
    return invalid("robot_token/admin_token", "is longer than " + std::to_string(kMaxTokenBytes) + " bytes");
  }
  if (!config.allow_test_tokens) {
    if (std::optional<std::string> weak = auth::token_weakness(config.admin_token)) {
      return invalid("admin_token", *weak + " (only a test may use such a token: allow_test_tokens, --allow-test-tokens)");
    }
    if (!config.robot_token.empty()) {
      if (std::optional<std::string> weak = auth::token_weakness(config.robot_token)) {
        return invalid("robot_token", *weak + " (only a test may use such a token: allow_test_tokens, "
                                              "--allow-test-tokens; better, leave it out and make robot credentials)");
      }
    }
  }
  const SessionLimits& l = config.limits;
  if (Status s = check_range("limits.max_message_bytes", l.max_message_bytes, 1024, proto::kAbsoluteMaxBodyBytes); !s) return s;
  if (Status s = check_range("limits.max_crop_pixels", l.max_crop_pixels, 16, kMaxConfigurableCropPixels); !s) return s;
  if (Status s = check_range("limits.max_crops_per_frame", l.max_crops_per_frame, 1, kMaxConfigurableCropsPerFrame); !s) return s;
  if (Status s = check_range("limits.max_frames_in_flight", l.max_frames_in_flight, 1, kMaxConfigurableFramesInFlight); !s) return s;
  if (Status s = check_range("limits.idle_timeout_ms", l.idle_timeout_ms, 100, 3'600'000); !s) return s;
  if (Status s = check_range("max_connections", config.max_connections, 1, kMaxConfigurableConnections); !s) return s;
  if (Status s = check_range("worker_threads", config.worker_threads, 0, kMaxWorkerThreads); !s) return s;
  if (Status s = check_range("admin_threads", config.admin_threads, 1, kMaxAdminThreads); !s) return s;
  // At least a few hundred poses; at most what the configuration bounds.
  if (Status s = check_range("survey_memory_budget_bytes", config.survey_memory_budget_bytes, 1u << 16,
                             kMaxConfigurableSurveyBytes);
      !s)
    return s;
  if (Status s = check_range("survey_max_bytes", config.survey_max_bytes, 1u << 16, config.survey_memory_budget_bytes);
      !s)
    return s;
  if (Status s = check_range("survey_idle_timeout_s", config.survey_idle_timeout_s, 1, kMaxSurveyIdleTimeoutS); !s)
    return s;
  if (Status s = check_range("io_batch_window_us", config.io_batch_window_us, 0, kMaxIoBatchWindow.count()); !s) return s;
  if (Status s = check_range("hint_radius_mm", config.hint_radius_mm, 0, 100'000); !s) return s;
  if (Status s = check_range("hint_max_age_ms", config.hint_max_age_ms, 0, 60'000); !s) return s;
  if (Status s = check_range("map_poll_interval_ms", config.map_poll_interval_ms, 50, 3'600'000); !s) return s;
  if (Status s = check_range("shutdown_grace_ms", config.shutdown_grace_ms, 0, 60'000); !s) return s;
  if (Status s = check_range("handshake_timeout_ms", config.handshake_timeout_ms, 100, 600'000); !s) return s;
  if (Status s = check_range("message_timeout_ms", config.message_timeout_ms, 100, 600'000); !s) return s;
  if (Status s = check_range("http_request_timeout_ms", config.http_request_timeout_ms, 100, 600'000); !s) return s;
  if (Status s = validate_feed_rate("feed_rate_hz", config.feed_rate_hz); !s) return s;
  if (Status s = validate_mqtt(config.mqtt); !s) return s;
  if (config.http_enabled && config.http_address.empty()) return invalid("http_address", "is empty");
  const CredentialThrottleLimits& t = config.credential_throttle;
  if (Status s = check_range("credential_throttle.first_delay_ms", t.first_delay_ms, 0, 60'000); !s) return s;
  if (Status s = check_range("credential_throttle.max_delay_ms", t.max_delay_ms, t.first_delay_ms, 60'000); !s) return s;
  if (Status s = check_range("credential_throttle.max_failures_per_address", t.max_failures_per_address, 1, 1'000'000); !s) return s;
  if (Status s = check_range("credential_throttle.forget_interval_ms", t.forget_interval_ms, 1, 86'400'000); !s) return s;
  static const std::set<std::string> kLevels = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  if (!kLevels.contains(config.log_level)) return invalid("log_level", "is '" + config.log_level + "'");
  static const std::set<std::string> kTargets = {"auto", "stderr", "journal"};
  if (!kTargets.contains(config.log_target)) {
    return invalid("log_target", "is '" + config.log_target + "' (auto, stderr or journal)");
  }
  return Status::Ok();
}

std::string transport_warning(const ServerConfig& config) {
  if (config.transport != transport::Kind::kPlain) return {};
  return "PLAIN TCP (transport \"plain\"): robots' and operators' credentials, crops and positions cross the network "
         "unencrypted, and clients cannot tell this server from another; use it only on a network you trust, or "
         "configure tls.certificate_file and tls.private_key_file";
}

std::vector<std::string> token_warnings(const ServerConfig& config) {
  std::vector<std::string> warnings;
  if (config.allow_test_tokens) {
    std::string weak;
    if (auto w = auth::token_weakness(config.admin_token)) weak += " admin_token " + *w + ";";
    if (!config.robot_token.empty()) {
      if (auto w = auth::token_weakness(config.robot_token)) weak += " robot_token " + *w + ";";
    }
    warnings.push_back("TEST TOKENS ALLOWED (allow_test_tokens): short and placeholder tokens are accepted;" +
                       (weak.empty() ? std::string(" none is in use now;") : weak) +
                       " never run a server on a real network like this");
  }
  if (!config.robot_token.empty()) {
    warnings.push_back(
        "legacy shared robot token configured (robot_token): anyone holding it may open positioning and survey "
        "sessions in ANY building; make per-building credentials (vlp-admin credentials make --role robot "
        "--building B --name N) and remove robot_token");
  }
  return warnings;
}

Expected<ServerConfig> parse_server_config_json(std::string_view json_text, ServerConfig base) {
  const json root = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return make_error(ErrorCode::kParseError, "config is not valid JSON");
  if (!root.is_object()) return make_error(ErrorCode::kParseError, "config must be a JSON object");

  VLP_RETURN_IF_ERROR(reject_unknown_keys(
      root,
      {"listen_address", "port", "data_dir", "database_path", "metrics_address", "metrics_port", "http_address",
       "http_port", "http_request_timeout_ms", "feed_rate_hz", "web_root",
       "robot_token", "admin_token", "allow_test_tokens", "limits", "max_connections", "worker_threads", "admin_threads",
       "survey_memory_budget_bytes", "survey_max_bytes", "survey_idle_timeout_s", "io_batch_window_us",
       "default_sync_policy", "hint_radius_mm", "hint_max_age_ms", "map_poll_interval_ms", "shutdown_grace_ms",
       "body_timeout_ms", "message_timeout_ms", "handshake_timeout_ms", "credential_throttle", "log_level",
       "log_target", "transport", "tls", "mqtt"},
      ""));
  ServerConfig c = std::move(base);
  VLP_RETURN_IF_ERROR(read_string(root, "listen_address", "", c.listen_address));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "port", "", c.port));
  VLP_RETURN_IF_ERROR(read_string(root, "data_dir", "", c.data_dir));
  VLP_RETURN_IF_ERROR(read_string(root, "database_path", "", c.database_path));
  // The HTTP side's keys were metrics_port and metrics_address while it
  // served /metrics alone; the former names still work, one name each.
  for (const auto& [name, former] :
       {std::pair{"http_port", "metrics_port"}, std::pair{"http_address", "metrics_address"}}) {
    if (root.contains(name) && root.contains(former)) {
      return invalid(former, std::string("is the former name of ") + name + "; give only one of them");
    }
  }
  VLP_RETURN_IF_ERROR(read_string(root, "metrics_address", "", c.http_address));
  VLP_RETURN_IF_ERROR(read_string(root, "http_address", "", c.http_address));
  for (const char* key : {"metrics_port", "http_port"}) {
    if (!root.contains(key)) continue;
    VLP_RETURN_IF_ERROR(read_unsigned(root, key, "", c.http_port));
    c.http_enabled = true;
  }
  VLP_RETURN_IF_ERROR(read_unsigned(root, "http_request_timeout_ms", "", c.http_request_timeout_ms));
  VLP_RETURN_IF_ERROR(read_number(root, "feed_rate_hz", "", c.feed_rate_hz));
  VLP_RETURN_IF_ERROR(read_string(root, "web_root", "", c.web_root));
  VLP_RETURN_IF_ERROR(read_string(root, "robot_token", "", c.robot_token));
  VLP_RETURN_IF_ERROR(read_string(root, "admin_token", "", c.admin_token));
  VLP_RETURN_IF_ERROR(read_bool(root, "allow_test_tokens", "", c.allow_test_tokens));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "max_connections", "", c.max_connections));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "worker_threads", "", c.worker_threads));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "admin_threads", "", c.admin_threads));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "survey_memory_budget_bytes", "", c.survey_memory_budget_bytes));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "survey_max_bytes", "", c.survey_max_bytes));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "survey_idle_timeout_s", "", c.survey_idle_timeout_s));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "io_batch_window_us", "", c.io_batch_window_us));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "hint_radius_mm", "", c.hint_radius_mm));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "hint_max_age_ms", "", c.hint_max_age_ms));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "map_poll_interval_ms", "", c.map_poll_interval_ms));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "shutdown_grace_ms", "", c.shutdown_grace_ms));
  if (root.contains("body_timeout_ms") && root.contains("message_timeout_ms")) {
    return invalid("body_timeout_ms", "is the former name of message_timeout_ms; give only one of them");
  }
  VLP_RETURN_IF_ERROR(read_unsigned(root, "body_timeout_ms", "", c.message_timeout_ms));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "message_timeout_ms", "", c.message_timeout_ms));
  VLP_RETURN_IF_ERROR(read_unsigned(root, "handshake_timeout_ms", "", c.handshake_timeout_ms));
  if (root.contains("credential_throttle")) {
    const json& throttle = root.at("credential_throttle");
    if (!throttle.is_object()) return invalid("credential_throttle", "must be an object");
    VLP_RETURN_IF_ERROR(reject_unknown_keys(
        throttle, {"first_delay_ms", "max_delay_ms", "max_failures_per_address", "forget_interval_ms"},
        "credential_throttle."));
    CredentialThrottleLimits& t = c.credential_throttle;
    VLP_RETURN_IF_ERROR(read_unsigned(throttle, "first_delay_ms", "credential_throttle.", t.first_delay_ms));
    VLP_RETURN_IF_ERROR(read_unsigned(throttle, "max_delay_ms", "credential_throttle.", t.max_delay_ms));
    VLP_RETURN_IF_ERROR(
        read_unsigned(throttle, "max_failures_per_address", "credential_throttle.", t.max_failures_per_address));
    VLP_RETURN_IF_ERROR(read_unsigned(throttle, "forget_interval_ms", "credential_throttle.", t.forget_interval_ms));
  }
  VLP_RETURN_IF_ERROR(read_string(root, "log_level", "", c.log_level));
  VLP_RETURN_IF_ERROR(read_string(root, "log_target", "", c.log_target));
  if (root.contains("transport")) {
    std::string text;
    VLP_RETURN_IF_ERROR(read_string(root, "transport", "", text));
    const std::optional<transport::Kind> kind = transport::parse_kind(text);
    if (!kind) return invalid("transport", "is '" + text + "', must be \"tls\" or \"plain\"");
    c.transport = *kind;
  }
  if (root.contains("tls")) {
    const json& tls = root.at("tls");
    if (!tls.is_object()) return invalid("tls", "must be an object");
    VLP_RETURN_IF_ERROR(reject_unknown_keys(
        tls, {"certificate_file", "private_key_file", "client_ca_file", "require_client_certificate"}, "tls."));
    VLP_RETURN_IF_ERROR(read_string(tls, "certificate_file", "tls.", c.tls.certificate_file));
    VLP_RETURN_IF_ERROR(read_string(tls, "private_key_file", "tls.", c.tls.private_key_file));
    VLP_RETURN_IF_ERROR(read_string(tls, "client_ca_file", "tls.", c.tls.client_ca_file));
    VLP_RETURN_IF_ERROR(read_bool(tls, "require_client_certificate", "tls.", c.tls.require_client_certificate));
  }
  if (root.contains("mqtt")) {
    const json& mqtt = root.at("mqtt");
    if (!mqtt.is_object()) return invalid("mqtt", "must be an object");
    VLP_RETURN_IF_ERROR(reject_unknown_keys(mqtt,
                                            {"enabled", "host", "port", "client_id", "qos", "topic_prefix",
                                             "keepalive_s", "rate_hz", "reconnect_max_s", "username",
                                             "password_file", "ca_file"},
                                            "mqtt."));
    MqttSettings& m = c.mqtt;
    VLP_RETURN_IF_ERROR(read_bool(mqtt, "enabled", "mqtt.", m.enabled));
    VLP_RETURN_IF_ERROR(read_string(mqtt, "host", "mqtt.", m.host));
    VLP_RETURN_IF_ERROR(read_unsigned(mqtt, "port", "mqtt.", m.port));
    VLP_RETURN_IF_ERROR(read_string(mqtt, "client_id", "mqtt.", m.client_id));
    VLP_RETURN_IF_ERROR(read_unsigned(mqtt, "qos", "mqtt.", m.qos));
    VLP_RETURN_IF_ERROR(read_string(mqtt, "topic_prefix", "mqtt.", m.topic_prefix));
    VLP_RETURN_IF_ERROR(read_unsigned(mqtt, "keepalive_s", "mqtt.", m.keepalive_s));
    VLP_RETURN_IF_ERROR(read_number(mqtt, "rate_hz", "mqtt.", m.rate_hz));
    VLP_RETURN_IF_ERROR(read_unsigned(mqtt, "reconnect_max_s", "mqtt.", m.reconnect_max_s));
    VLP_RETURN_IF_ERROR(read_string(mqtt, "username", "mqtt.", m.username));
    VLP_RETURN_IF_ERROR(read_string(mqtt, "password_file", "mqtt.", m.password_file));
    VLP_RETURN_IF_ERROR(read_string(mqtt, "ca_file", "mqtt.", m.ca_file));
  }
  if (root.contains("default_sync_policy")) {
    std::string text;
    VLP_RETURN_IF_ERROR(read_string(root, "default_sync_policy", "", text));
    Expected<SyncPolicy> policy = parse_sync_policy(text);
    if (!policy) return invalid("default_sync_policy", policy.error().message);
    c.default_sync_policy = *policy;
  }
  if (root.contains("limits")) {
    const json& limits = root.at("limits");
    if (!limits.is_object()) return invalid("limits", "must be an object");
    VLP_RETURN_IF_ERROR(reject_unknown_keys(limits,
                                            {"max_message_bytes", "max_crop_pixels", "max_crops_per_frame",
                                             "max_frames_in_flight", "idle_timeout_ms"},
                                            "limits."));
    VLP_RETURN_IF_ERROR(read_unsigned(limits, "max_message_bytes", "limits.", c.limits.max_message_bytes));
    VLP_RETURN_IF_ERROR(read_unsigned(limits, "max_crop_pixels", "limits.", c.limits.max_crop_pixels));
    VLP_RETURN_IF_ERROR(read_unsigned(limits, "max_crops_per_frame", "limits.", c.limits.max_crops_per_frame));
    VLP_RETURN_IF_ERROR(read_unsigned(limits, "max_frames_in_flight", "limits.", c.limits.max_frames_in_flight));
    VLP_RETURN_IF_ERROR(read_unsigned(limits, "idle_timeout_ms", "limits.", c.limits.idle_timeout_ms));
  }
  return c;
}

Expected<ServerConfig> load_server_config_file(const std::string& path, ServerConfig base) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return make_error(ErrorCode::kIoError, "cannot read config file " + path + ": " + ec.message());
  if (size > kMaxConfigFileBytes) {
    return make_error(ErrorCode::kLimitExceeded, "config file " + path + " is " + std::to_string(size) +
                                                     " bytes, above " + std::to_string(kMaxConfigFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIoError, "cannot open config file " + path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Expected<ServerConfig> parsed = parse_server_config_json(text, std::move(base));
  if (!parsed) return make_error(parsed.error().code, path + ": " + parsed.error().message);
  return parsed;
}

}  // namespace vlp::server
