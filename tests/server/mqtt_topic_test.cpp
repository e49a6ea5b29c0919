// MQTT topics: ids that hold MQTT's separators and wildcards stay one
// level each, and the prefix is refused where a broker would misread it.
#include "server/mqtt_topic.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(MqttTopicTest, APlainRobotGetsFourLevels) {
  EXPECT_EQ(mqtt_pose_topic("vlp", "lab-a", "r1"), "vlp/lab-a/r1/pose");
  EXPECT_EQ(mqtt_pose_topic("site/7", "Hall 2", "amr_03"), "site/7/Hall 2/amr_03/pose");
}

TEST(MqttTopicTest, SeparatorsWildcardsAndThePercentAreEncoded) {
  EXPECT_EQ(mqtt_topic_level("a/b"), "a%2Fb");
  EXPECT_EQ(mqtt_topic_level("+"), "%2B");
  EXPECT_EQ(mqtt_topic_level("#1"), "%231");
  EXPECT_EQ(mqtt_topic_level("50%"), "50%25");
  // So that an id that looks encoded is not confused with one that was.
  EXPECT_NE(mqtt_topic_level("a%2Fb"), mqtt_topic_level("a/b"));
  EXPECT_EQ(mqtt_pose_topic("vlp", "b/+", "#"), "vlp/b%2F%2B/%23/pose");
  EXPECT_EQ(mqtt_topic_level("$SYS"), "$SYS");  // not at the topic's start: no special meaning
}

TEST(MqttTopicTest, PrefixesABrokerWouldMisreadAreRefusedWithTheValue) {
  EXPECT_TRUE(validate_mqtt_topic_prefix("vlp").ok());
  EXPECT_TRUE(validate_mqtt_topic_prefix("factory/vlp").ok());
  for (const char* bad : {"", "vlp/+", "vlp/#", "/vlp", "vlp/", "a//b", "$SYS", "has space", "tab\t"}) {
    const Status s = validate_mqtt_topic_prefix(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.error().message.find("mqtt.topic_prefix"), std::string::npos) << s.error().message;
  }
  EXPECT_FALSE(validate_mqtt_topic_prefix(std::string(257, 'a')).ok());
}

}  // namespace
}  // namespace vlp::server
