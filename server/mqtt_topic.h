#pragma once
// MQTT topics of positions: <prefix>/<building>/<robot>/pose (docs/server.md
// "MQTT"). Buildings and robot ids are printable ASCII (handshake.cpp) and
// may hold '/', '+' and '#', which MQTT reads as level separators and
// wildcards: those, and '%' itself, are percent-encoded ("%2F", "%2B",
// "%23", "%25"), so that every robot has one topic of exactly four levels
// and a subscriber can decode its ids back.
//
// Thread safety: pure functions.

#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp::server {

// One topic level: '/', '+', '#' and '%' percent-encoded, the rest as is.
std::string mqtt_topic_level(std::string_view id);

std::string mqtt_pose_topic(std::string_view prefix, std::string_view building, std::string_view robot_id);

// A prefix is 1..kMaxMqttTopicPrefixBytes printable ASCII, with no wildcard
// ('+', '#'), no empty level (leading, trailing or doubled '/'), and no
// leading '$' (brokers keep those topics, $SYS, for themselves).
Status validate_mqtt_topic_prefix(std::string_view prefix);

}  // namespace vlp::server
