#include "server/server_config.h"

#include "server/io_loop.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(ServerConfig, JsonOverridesDefaultsAndKeepsTheRest) {
  Expected<ServerConfig> c = parse_server_config_json(
      R"({"port": 0, "admin_token": "a-bootstrap-token-of-32-characters", "limits": {"max_frames_in_flight": 3}, "default_sync_policy": "latest"})");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->port, 0);
  EXPECT_EQ(c->limits.max_frames_in_flight, 3u);
  EXPECT_EQ(c->limits.max_crops_per_frame, SessionLimits{}.max_crops_per_frame);
  EXPECT_EQ(c->default_sync_policy, SyncPolicy::kLatest);
  EXPECT_TRUE(validate(*c).ok());
}

TEST(ServerConfig, UnknownKeyIsAnErrorNamingIt) {
  Expected<ServerConfig> c = parse_server_config_json(R"({"limits": {"max_frames_in_fligth": 3}})");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("max_frames_in_fligth"), std::string::npos);
}

TEST(ServerConfig, WrongTypesAndOverflowAreRefused) {
  EXPECT_FALSE(parse_server_config_json(R"({"port": "7700"})").ok());
  EXPECT_FALSE(parse_server_config_json(R"({"port": 70000})").ok());
  EXPECT_FALSE(parse_server_config_json(R"({"port": -1})").ok());
  EXPECT_FALSE(parse_server_config_json("not json").ok());
}

TEST(ServerConfig, ValidateRefusesOutOfRangeLimitsAndEmptyAdminToken) {
  ServerConfig c;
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
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "a-bootstrap-token-of-32-characters", "io_batch_window_us": 0})");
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
  ServerConfig c;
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
  ServerConfig c;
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
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "t", "allow_test_tokens": true})");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_TRUE(c->allow_test_tokens);
  EXPECT_TRUE(validate(*c).ok());
  EXPECT_FALSE(parse_server_config_json(R"({"allow_test_tokens": "yes"})").ok());
}

}  // namespace
}  // namespace vlp::server
