// The journal records' fields (server/journal_sink.h).
#include "server/journal_sink.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/log_fields.h"

namespace vlp::server {
namespace {

bool has(const std::vector<std::string>& fields, const std::string& field) {
  return std::find(fields.begin(), fields.end(), field) != fields.end();
}

TEST(JournalFields, SessionAndRobotBecomeFields) {
  const std::string message = session_log_tag(12, "10.0.0.5:51234", "r7") + " idle for 30000 ms; closing";
  const std::vector<std::string> f = journal_fields(spdlog::level::info, message, "vlp-server");
  EXPECT_TRUE(has(f, "MESSAGE=" + message));
  EXPECT_TRUE(has(f, "PRIORITY=6"));  // LOG_INFO
  EXPECT_TRUE(has(f, "SYSLOG_IDENTIFIER=vlp-server"));
  EXPECT_TRUE(has(f, "SESSION=12"));
  EXPECT_TRUE(has(f, "PEER=10.0.0.5:51234"));
  EXPECT_TRUE(has(f, "ROBOT_ID=r7"));
}

TEST(JournalFields, ARobotsPipelineLineHasOnlyTheRobot) {
  const std::vector<std::string> f =
      journal_fields(spdlog::level::warn, robot_log_tag("r 9") + " stored learning not used", "vlp-server");
  EXPECT_TRUE(has(f, "ROBOT_ID=r 9"));
  EXPECT_TRUE(has(f, "PRIORITY=4"));  // LOG_WARNING
  EXPECT_EQ(f.size(), 4u);
}

TEST(JournalFields, PlainLinesHaveNoExtraFieldsAndLevelsMapToSyslog) {
  const std::vector<std::string> f = journal_fields(spdlog::level::err, "map check failed", "x");
  EXPECT_EQ(f.size(), 3u);
  EXPECT_TRUE(has(f, "PRIORITY=3"));  // LOG_ERR
  EXPECT_TRUE(has(journal_fields(spdlog::level::debug, "m", "x"), "PRIORITY=7"));
  EXPECT_TRUE(has(journal_fields(spdlog::level::trace, "m", "x"), "PRIORITY=7"));
  EXPECT_TRUE(has(journal_fields(spdlog::level::critical, "m", "x"), "PRIORITY=2"));
}

}  // namespace
}  // namespace vlp::server
