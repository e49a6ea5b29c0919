// Where the server logs (server/log_target.h) and its config key.
#include "server/log_target.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

#include "server/server_config.h"

namespace vlp::server {
namespace {

// JOURNAL_STREAM as systemd sets it: stderr's own device and inode.
std::string stream_of_stderr() {
  struct stat st {};
  EXPECT_EQ(::fstat(STDERR_FILENO, &st), 0);
  return std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
}

class LogTargetTest : public ::testing::Test {
 protected:
  void TearDown() override { ::unsetenv("JOURNAL_STREAM"); }
};

TEST_F(LogTargetTest, AutoIsTheJournalOnlyWhenStderrIsTheJournalsStream) {
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(stderr_is_journal());
  EXPECT_EQ(resolve_log_target("auto"), LogTarget::kStderr);
  ::setenv("JOURNAL_STREAM", stream_of_stderr().c_str(), 1);
  EXPECT_TRUE(stderr_is_journal());
  EXPECT_EQ(resolve_log_target("auto"), LogTarget::kJournal);
  // A stream inherited by a process whose stderr was redirected since.
  ::setenv("JOURNAL_STREAM", "1:2", 1);
  EXPECT_FALSE(stderr_is_journal());
  EXPECT_EQ(resolve_log_target("auto"), LogTarget::kStderr);
  ::setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(stderr_is_journal());
}

TEST_F(LogTargetTest, ExplicitTargetsWin) {
  ::setenv("JOURNAL_STREAM", stream_of_stderr().c_str(), 1);
  EXPECT_EQ(resolve_log_target("stderr"), LogTarget::kStderr);
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_EQ(resolve_log_target("journal"), LogTarget::kJournal);
}

TEST(LogTargetConfig, IsReadFromJsonAndValidated) {
  EXPECT_EQ(ServerConfig{}.log_target, "auto");
  Expected<ServerConfig> c = parse_server_config_json(R"({"admin_token": "Zk3q9VxP2mLw8RtY5nBc", "transport": "plain", "log_target": "journal"})");
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->log_target, "journal");
  EXPECT_TRUE(validate(*c).ok());
  c->log_target = "syslog";
  const Status s = validate(*c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("log_target"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace vlp::server
