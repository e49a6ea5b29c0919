#include "server/server_config.h"

#include "server/io_loop.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

// The cases below are about other settings: the transport is chosen
// explicitly (plain TCP), as validate() requires.
ServerConfig plain() {
  ServerConfig c;
  c.transport = transport::Kind::kPlain;
  return c;
}

TEST(ServerConfig, JsonOverridesDefaultsAndKeepsTheRest) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"port": 0, "admin_token": "a-bootstrap-token-of-32-characters", "limits": {"max_frames_in_flight": 3}, "default_sync_policy": "latest"})", plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->port, 0);
  EXPECT_EQ(c->limits.max_frames_in_flight, 3u);
  EXPECT_EQ(c->limits.max_crops_per_frame, SessionLimits{}.max_crops_per_frame);
  EXPECT_EQ(c->default_sync_policy, SyncPolicy::kLatest);
  EXPECT_TRUE(validate(*c).ok());
}

TEST(ServerConfig, UnknownKeyIsAnErrorNamingIt) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"limits": {"max_frames_in_fligth": 3}})", plain());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("max_frames_in_fligth"), std::string::npos);
}

TEST(ServerConfig, WrongTypesAndOverflowAreRefused) {
  EXPECT_FALSE(parse_server_config_json(R"({"port": "7700"})", plain()).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"port": 70000})", plain()).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"port": -1})", plain()).ok());
  EXPECT_FALSE(parse_server_config_json("not json").ok());
}

TEST(ServerConfig, ValidateRefusesOutOfRangeLimitsAndEmptyAdminToken) {
  ServerConfig c = plain();
  c.admin_token = "";
  EXPECT_FALSE(validate(c).ok());
  c.admin_token = "a-bootstrap-token-of-32-characters";
  EXPECT_TRUE(validate(c).ok());
  c.limits.max_frames_in_flight = 0;
  EXPECT_FALSE(validate(c).ok());
  c.limits.max_frames_in_flight = kMaxConfigurableFramesInFlight + 1;
  EXPECT_FALSE(validate(c).ok());
}

TEST(ServerConfig, IoBatchWindowIsReadAndBounded) {
  EXPECT_EQ(ServerConfig{}.io_batch_window_us, 1000u);
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "a-bootstrap-token-of-32-characters", "io_batch_window_us": 0})", plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->io_batch_window_us, 0u);
  EXPECT_TRUE(validate(*c).ok());
  c->io_batch_window_us = static_cast<std::uint32_t>(kMaxIoBatchWindow.count());
  EXPECT_TRUE(validate(*c).ok());
  c->io_batch_window_us += 1;
  const Status over = validate(*c);
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.error().message.find("io_batch_window_us"), std::string::npos) << over.error().message;
}

// The tokens of the deploy/ example, empty and short ones: the server does
// not start on them, unless the configuration says it is a test.
TEST(ServerConfig, WeakTokensAreRefusedUnlessTestTokensAreAllowed) {
  ServerConfig c = plain();
  for (const char* weak : {"change-me-admin", "short", "PLACEHOLDER-placeholder-placeholder"}) {
    c.admin_token = weak;
    const Status s = validate(c);
    ASSERT_FALSE(s.ok()) << weak;
    EXPECT_NE(s.error().message.find("admin_token"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find("allow_test_tokens"), std::string::npos) << s.error().message;
  }
  c.admin_token = "a-bootstrap-token-of-32-characters";
  c.robot_token = "change-me-robots";
  const Status robot = validate(c);
  ASSERT_FALSE(robot.ok());
  EXPECT_NE(robot.error().message.find("robot_token"), std::string::npos) << robot.error().message;

  c.allow_test_tokens = true;
  c.admin_token = "t";
  EXPECT_TRUE(validate(c).ok());
  c.admin_token = "";  // even a test needs a bootstrap token
  EXPECT_FALSE(validate(c).ok());
}

TEST(ServerConfig, TestTokensAndTheSharedRobotTokenAreWarnedAbout) {
  ServerConfig c = plain();
  c.admin_token = "a-bootstrap-token-of-32-characters";
  EXPECT_TRUE(token_warnings(c).empty());
  c.robot_token = "a-shared-robot-token-of-32-chars";
  std::vector<std::string> w = token_warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("ANY building"), std::string::npos) << w[0];
  c.allow_test_tokens = true;
  c.admin_token = "t";
  w = token_warnings(c);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("TEST TOKENS ALLOWED"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("admin_token"), std::string::npos) << w[0];
}

TEST(ServerConfig, AllowTestTokensIsReadFromJsonAsABoolean) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "t", "allow_test_tokens": true})", plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_TRUE(c->allow_test_tokens);
  EXPECT_TRUE(validate(*c).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"allow_test_tokens": "yes"})", plain()).ok());
}

TEST(ServerConfig, SurveyLimitsAndTheAdminPoolAreReadAndBounded) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "a-bootstrap-token-of-32-characters",
          "admin_threads": 3, "survey_memory_budget_bytes": 1048576,
          "survey_max_bytes": 524288, "survey_idle_timeout_s": 600})", plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->admin_threads, 3u);
  EXPECT_EQ(c->survey_memory_budget_bytes, 1048576u);
  EXPECT_EQ(c->survey_max_bytes, 524288u);
  EXPECT_EQ(c->survey_idle_timeout_s, 600u);
  EXPECT_TRUE(validate(*c).ok());
  ServerConfig bad = *c;
  bad.survey_max_bytes = bad.survey_memory_budget_bytes + 1;  // one survey cannot hold more than all
  const Status over = validate(bad);
  ASSERT_FALSE(over.ok());
  EXPECT_NE(over.error().message.find("survey_max_bytes"), std::string::npos) << over.error().message;
  bad = *c;
  bad.admin_threads = 0;
  EXPECT_FALSE(validate(bad).ok());
  bad = *c;
  bad.survey_idle_timeout_s = 0;
  EXPECT_FALSE(validate(bad).ok());
  ServerConfig defaults = plain();
  defaults.admin_token = "a-bootstrap-token-of-32-characters";
  EXPECT_TRUE(validate(defaults).ok()) << "the defaults are valid";
}

TEST(ServerConfig, DeadlinesAndTheCredentialThrottleAreConfigurable) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "a-bootstrap-token-of-32-characters",
          "handshake_timeout_ms": 300, "message_timeout_ms": 400,
          "credential_throttle": {"first_delay_ms": 10, "max_delay_ms": 50, "max_failures_per_address": 3,
                                  "forget_interval_ms": 1000}})", plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->handshake_timeout_ms, 300u);
  EXPECT_EQ(c->message_timeout_ms, 400u);
  EXPECT_EQ(c->credential_throttle.first_delay_ms, 10u);
  EXPECT_EQ(c->credential_throttle.max_delay_ms, 50u);
  EXPECT_EQ(c->credential_throttle.max_failures_per_address, 3u);
  EXPECT_EQ(c->credential_throttle.forget_interval_ms, 1000u);
  EXPECT_TRUE(validate(*c).ok());
  // The former name of message_timeout_ms still works, but not both at once.
  Expected<ServerConfig> old = parse_server_config_json(R"({"body_timeout_ms": 1234})", plain());
  ASSERT_TRUE(old.ok()) << old.error().message;
  EXPECT_EQ(old->message_timeout_ms, 1234u);
  Expected<ServerConfig> both = parse_server_config_json(R"({"body_timeout_ms": 1, "message_timeout_ms": 2})", plain());
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().message.find("body_timeout_ms"), std::string::npos);
  Expected<ServerConfig> typo = parse_server_config_json(R"({"credential_throttle": {"first_delay": 1}})", plain());
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("credential_throttle.first_delay"), std::string::npos);
}

TEST(ServerConfig, ValidateRefusesDeadlinesAndDelaysOutOfRange) {
  ServerConfig c = plain();
  c.admin_token = "a-bootstrap-token-of-32-characters";
  c.handshake_timeout_ms = 10;
  Status s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("handshake_timeout_ms"), std::string::npos);
  c = plain();
  c.admin_token = "a-bootstrap-token-of-32-characters";
  c.credential_throttle.first_delay_ms = 500;
  c.credential_throttle.max_delay_ms = 100;
  s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("credential_throttle.max_delay_ms"), std::string::npos);
  c.credential_throttle.max_delay_ms = 500;
  c.credential_throttle.max_failures_per_address = 0;
  EXPECT_FALSE(validate(c).ok());
}

TEST(ServerConfig, TheHttpSideIsOffUntilAPortIsGivenUnderEitherName) {
  Expected<ServerConfig> none = parse_server_config_json(R"({"admin_token": "a"})", plain());
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->http_enabled);
  Expected<ServerConfig> c = parse_server_config_json(R"({"http_port": 9470, "http_address": "0.0.0.0", "http_request_timeout_ms": 2500})", plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_TRUE(c->http_enabled);
  EXPECT_EQ(c->http_port, 9470);
  EXPECT_EQ(c->http_address, "0.0.0.0");
  EXPECT_EQ(c->http_request_timeout_ms, 2500u);
  Expected<ServerConfig> former = parse_server_config_json(R"({"metrics_port": 0, "metrics_address": "::1"})", plain());
  ASSERT_TRUE(former.ok()) << former.error().message;
  EXPECT_TRUE(former->http_enabled);
  EXPECT_EQ(former->http_port, 0);
  EXPECT_EQ(former->http_address, "::1");
  Expected<ServerConfig> both = parse_server_config_json(R"({"metrics_port": 1, "http_port": 2})", plain());
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().message.find("metrics_port"), std::string::npos) << both.error().message;
  ServerConfig bad;
  bad.admin_token = "a";
  bad.http_request_timeout_ms = 10;
  EXPECT_FALSE(validate(bad).ok());
}

TEST(ServerConfigTest, FeedRateIsANumberInItsRange) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"feed_rate_hz": 2.5})");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_DOUBLE_EQ(c->feed_rate_hz, 2.5);
  EXPECT_DOUBLE_EQ(ServerConfig{}.feed_rate_hz, 10.0);
  EXPECT_FALSE(parse_server_config_json(R"({"feed_rate_hz": "fast"})").ok());
  for (double rate : {0.05, 100.5, std::nan("")}) {
    ServerConfig bad;
    bad.admin_token = "a-long-enough-admin-token-for-tests";
    bad.allow_test_tokens = true;
    bad.transport = transport::Kind::kPlain;
    bad.feed_rate_hz = rate;
    const Status s = validate(bad);
    ASSERT_FALSE(s.ok()) << rate;
    EXPECT_NE(s.error().message.find("feed_rate_hz"), std::string::npos) << s.error().message;
  }
}

TEST(ServerConfig, TlsIsTheDefaultAndNeedsACertificateOrAnExplicitPlainChoice) {
  ServerConfig c;
  c.admin_token = "a-bootstrap-token-of-32-characters";
  EXPECT_EQ(c.transport, transport::Kind::kTls);
  const Status missing = validate(c);
  ASSERT_FALSE(missing.ok());
  // The message says how to make a certificate and how to choose plain TCP.
  EXPECT_NE(missing.error().message.find("make-test-certificates.sh"), std::string::npos) << missing.error().message;
  EXPECT_NE(missing.error().message.find("\"transport\": \"plain\""), std::string::npos) << missing.error().message;
  c.tls.certificate_file = "server.pem";
  c.tls.private_key_file = "server.key";
  EXPECT_TRUE(validate(c).ok());  // the files themselves are read at start (transport/tls_context.h)
  EXPECT_TRUE(transport_warning(c).empty());
  c.tls.require_client_certificate = true;
  EXPECT_NE(validate(c).error().message.find("client_ca_file"), std::string::npos);
  c.tls.client_ca_file = "ca.pem";
  EXPECT_TRUE(validate(c).ok());

  c.transport = transport::Kind::kPlain;  // plain with TLS settings: which one was meant?
  EXPECT_NE(validate(c).error().message.find("choose one"), std::string::npos);
  c.tls = {};
  EXPECT_TRUE(validate(c).ok());
  EXPECT_NE(transport_warning(c).find("PLAIN TCP"), std::string::npos);
}

TEST(ServerConfig, TransportAndTlsAreReadFromJsonAndChecked) {
  Expected<ServerConfig> c = parse_server_config_json(
      R"({"admin_token": "a-bootstrap-token-of-32-characters", "transport": "tls",
          "tls": {"certificate_file": "/etc/vlp/server.pem", "private_key_file": "/etc/vlp/server.key",
                  "client_ca_file": "/etc/vlp/robots-ca.pem", "require_client_certificate": true}})");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->transport, transport::Kind::kTls);
  EXPECT_EQ(c->tls.certificate_file, "/etc/vlp/server.pem");
  EXPECT_EQ(c->tls.private_key_file, "/etc/vlp/server.key");
  EXPECT_EQ(c->tls.client_ca_file, "/etc/vlp/robots-ca.pem");
  EXPECT_TRUE(c->tls.require_client_certificate);
  EXPECT_TRUE(validate(*c).ok());
  Expected<ServerConfig> plain_json = parse_server_config_json(R"({"transport": "plain"})");
  ASSERT_TRUE(plain_json.ok());
  EXPECT_EQ(plain_json->transport, transport::Kind::kPlain);

  const Expected<ServerConfig> bogus = parse_server_config_json(R"({"transport": "ssl"})");
  ASSERT_FALSE(bogus.ok());
  EXPECT_NE(bogus.error().message.find("\"tls\" or \"plain\""), std::string::npos) << bogus.error().message;
  const Expected<ServerConfig> misspelt = parse_server_config_json(R"({"tls": {"certificate": "x"}})");
  ASSERT_FALSE(misspelt.ok());
  EXPECT_NE(misspelt.error().message.find("tls.certificate"), std::string::npos) << misspelt.error().message;
  EXPECT_FALSE(parse_server_config_json(R"({"tls": "server.pem"})").ok());
  EXPECT_FALSE(parse_server_config_json(R"({"tls": {"require_client_certificate": "yes"}})").ok());
}

TEST(ServerConfig, MqttIsOffByDefaultAndReadFromItsSection) {
  const MqttSettings defaults;
  EXPECT_FALSE(defaults.enabled);
  EXPECT_EQ(defaults.port, 1883);
  EXPECT_EQ(defaults.qos, 0u);
  EXPECT_EQ(defaults.topic_prefix, "vlp");
  Expected<ServerConfig> c = parse_server_config_json(
      R"({"admin_token": "a-bootstrap-token-of-32-characters",
          "mqtt": {"enabled": true, "host": "broker.lan", "port": 8883, "client_id": "vlp-1", "qos": 1,
                   "topic_prefix": "site/vlp", "keepalive_s": 20, "rate_hz": 5, "reconnect_max_s": 10,
                   "username": "vlp", "password_file": "/etc/vlp/mqtt.password", "ca_file": "/etc/vlp/ca.pem"}})",
      plain());
  ASSERT_TRUE(c.ok()) << c.error().message;
  const MqttSettings& m = c->mqtt;
  EXPECT_TRUE(m.enabled);
  EXPECT_EQ(m.host, "broker.lan");
  EXPECT_EQ(m.port, 8883);
  EXPECT_EQ(m.client_id, "vlp-1");
  EXPECT_EQ(m.qos, 1u);
  EXPECT_EQ(m.topic_prefix, "site/vlp");
  EXPECT_EQ(m.keepalive_s, 20u);
  EXPECT_DOUBLE_EQ(m.rate_hz, 5.0);
  EXPECT_EQ(m.reconnect_max_s, 10u);
  EXPECT_EQ(m.username, "vlp");
  EXPECT_EQ(m.password_file, "/etc/vlp/mqtt.password");
  EXPECT_EQ(m.ca_file, "/etc/vlp/ca.pem");
  EXPECT_TRUE(validate(*c).ok()) << validate(*c).error().message;
}

TEST(ServerConfig, MqttUnknownKeysAndWrongTypesAreRefusedNamingTheField) {
  Expected<ServerConfig> typo = parse_server_config_json(R"({"mqtt": {"enable": true}})", plain());
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("mqtt.enable"), std::string::npos) << typo.error().message;
  EXPECT_FALSE(parse_server_config_json(R"({"mqtt": true})", plain()).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"mqtt": {"enabled": "yes"}})", plain()).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"mqtt": {"port": 70000}})", plain()).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"mqtt": {"qos": -1}})", plain()).ok());
}

TEST(ServerConfig, MqttValuesOutOfRangeAreRefusedWithTheFieldAndValue) {
  const auto refused = [](const std::function<void(MqttSettings&)>& change, const std::string& field) {
    ServerConfig c = plain();
    c.admin_token = "a-bootstrap-token-of-32-characters";
    c.mqtt.enabled = true;
    change(c.mqtt);
    const Status s = validate(c);
    ASSERT_FALSE(s.ok()) << field;
    EXPECT_NE(s.error().message.find(field), std::string::npos) << s.error().message;
  };
  refused([](MqttSettings& m) { m.qos = 2; }, "mqtt.qos");
  refused([](MqttSettings& m) { m.port = 0; }, "mqtt.port");
  refused([](MqttSettings& m) { m.host = ""; }, "mqtt.host");
  refused([](MqttSettings& m) { m.keepalive_s = 4; }, "mqtt.keepalive_s");
  refused([](MqttSettings& m) { m.keepalive_s = 3601; }, "mqtt.keepalive_s");
  refused([](MqttSettings& m) { m.rate_hz = 0.0; }, "mqtt.rate_hz");
  refused([](MqttSettings& m) { m.rate_hz = std::nan(""); }, "mqtt.rate_hz");
  refused([](MqttSettings& m) { m.reconnect_max_s = 0; }, "mqtt.reconnect_max_s");
  refused([](MqttSettings& m) { m.topic_prefix = "vlp/#"; }, "mqtt.topic_prefix");
  refused([](MqttSettings& m) { m.client_id = std::string(129, 'x'); }, "mqtt.client_id");
  refused([](MqttSettings& m) { m.password_file = "/etc/vlp/mqtt.password"; }, "mqtt.password_file");
  // Checked while off too: switching it on must not reveal a mistake.
  ServerConfig off = plain();
  off.admin_token = "a-bootstrap-token-of-32-characters";
  off.mqtt.qos = 2;
  EXPECT_FALSE(validate(off).ok());
}

}  // namespace
}  // namespace vlp::server
