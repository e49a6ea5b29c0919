// The session and robot read back out of log lines (server/log_fields.h).
#include "server/log_fields.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(LogFields, SessionTagRoundTrips) {
  const std::string tag = session_log_tag(12, "10.0.0.5:51234", "r7");
  EXPECT_EQ(tag, "[session 12 10.0.0.5:51234 robot r7]");
  const LogSubject s = log_subject(tag + " robot session in 'lab-a'");
  EXPECT_EQ(s.session, "12");
  EXPECT_EQ(s.peer, "10.0.0.5:51234");
  EXPECT_EQ(s.robot_id, "r7");
}

TEST(LogFields, SessionBeforeTheHandshakeHasNoRobot) {
  const std::string tag = session_log_tag(3, "::1:40000", "");
  EXPECT_EQ(tag, "[session 3 ::1:40000]");
  const LogSubject s = log_subject(tag + " connected");
  EXPECT_EQ(s.session, "3");
  EXPECT_EQ(s.peer, "::1:40000");
  EXPECT_EQ(s.robot_id, "");
}

TEST(LogFields, RobotIdsWithBracketsSpacesAndBackslashesComeBackWhole) {
  // Printable ASCII is a valid robot id (server/handshake.h); these could
  // end a tag that did not escape them.
  for (const std::string id : {"a] b", "x\\]y", "robot 7", "]", "\\", "a\\"}) {
    const LogSubject in_session = log_subject(session_log_tag(9, "127.0.0.1:1", id) + " closed] by peer");
    EXPECT_EQ(in_session.robot_id, id);
    EXPECT_EQ(in_session.session, "9");
    const LogSubject alone = log_subject(robot_log_tag(id) + " map version 1 -> 2 [x]");
    EXPECT_EQ(alone.robot_id, id);
    EXPECT_EQ(alone.session, "");
  }
}

TEST(LogFields, RobotTag) {
  EXPECT_EQ(robot_log_tag("r7"), "[robot r7]");
  EXPECT_EQ(log_subject("[robot r7] stored learning not used: bad").robot_id, "r7");
}

TEST(LogFields, OtherLinesNameNobody) {
  for (const char* line : {"robot listener accept failed: EMFILE", "map store /var/lib/vlp/maps.db",
                           "[session x 1.2.3.4:5] not a session id", "[session 12 1.2.3.4:5 robot r7 unterminated",
                           "[session 12]", "[robot ] empty id", "[robot unterminated", ""}) {
    const LogSubject s = log_subject(line);
    EXPECT_EQ(s.session, "") << line;
    EXPECT_EQ(s.peer, "") << line;
    EXPECT_EQ(s.robot_id, "") << line;
  }
}

}  // namespace
}  // namespace vlp::server
