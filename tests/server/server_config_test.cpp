#include "server/server_config.h"

#include "server/io_loop.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(ServerConfig, JsonOverridesDefaultsAndKeepsTheRest) {
  Expected<ServerConfig> c = parse_server_config_json(
      R"({"port": 0, "admin_token": "a", "limits": {"max_frames_in_flight": 3}, "default_sync_policy": "latest"})");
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
  c.admin_token = "a";
  EXPECT_TRUE(validate(c).ok());
  c.limits.max_frames_in_flight = 0;
  EXPECT_FALSE(validate(c).ok());
  c.limits.max_frames_in_flight = kMaxConfigurableFramesInFlight + 1;
  EXPECT_FALSE(validate(c).ok());
}

TEST(ServerConfig, IoBatchWindowIsReadAndBounded) {
  EXPECT_EQ(ServerConfig{}.io_batch_window_us, 1000u);
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "a", "io_batch_window_us": 0})");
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

TEST(ServerConfig, SurveyLimitsAndTheAdminPoolAreReadAndBounded) {
  Expected<ServerConfig> c = parse_server_config_json(
      R"({"admin_token": "a", "admin_threads": 3, "survey_memory_budget_bytes": 1048576,
          "survey_max_bytes": 524288, "survey_idle_timeout_s": 600})");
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
  ServerConfig defaults;
  defaults.admin_token = "a";
  EXPECT_TRUE(validate(defaults).ok()) << "the defaults are valid";
}

}  // namespace
}  // namespace vlp::server
