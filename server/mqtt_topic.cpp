#include "server/mqtt_topic.h"

#include "server/mqtt_settings.h"

namespace vlp::server {

std::string mqtt_topic_level(std::string_view id) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  out.reserve(id.size());
  for (const char c : id) {
    if (c == '/' || c == '+' || c == '#' || c == '%') {
      const auto byte = static_cast<unsigned char>(c);
      out += '%';
      out += kHex[byte >> 4];
      out += kHex[byte & 0xF];
    } else {
      out += c;
    }
  }
  return out;
}

std::string mqtt_pose_topic(std::string_view prefix, std::string_view building, std::string_view robot_id) {
  std::string topic(prefix);
  topic += '/';
  topic += mqtt_topic_level(building);
  topic += '/';
  topic += mqtt_topic_level(robot_id);
  topic += "/pose";
  return topic;
}

Status validate_mqtt_topic_prefix(std::string_view prefix) {
  const auto refuse = [&](const std::string& why) {
    return make_error(ErrorCode::kInvalidArgument,
                      "config field 'mqtt.topic_prefix' is \"" + std::string(prefix) + "\": " + why);
  };
  if (prefix.empty() || prefix.size() > kMaxMqttTopicPrefixBytes) {
    return refuse("must be 1.." + std::to_string(kMaxMqttTopicPrefixBytes) + " characters");
  }
  for (const char c : prefix) {
    if (c < 0x21 || c > 0x7e) return refuse("must be printable ASCII without spaces");
    if (c == '+' || c == '#') return refuse("must not hold the MQTT wildcards '+' or '#'");
  }
  if (prefix.front() == '/' || prefix.back() == '/' || prefix.find("//") != std::string_view::npos) {
    return refuse("must not have an empty level (a leading, trailing or doubled '/')");
  }
  if (prefix.front() == '$') return refuse("must not begin with '$' (the broker's own topics, such as $SYS)");
  return Status::Ok();
}

}  // namespace vlp::server
