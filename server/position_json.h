#pragma once
// A robot's position and board entry as JSON, in one place, so that the
// HTTP API (http_api.h) and the live feed (feed_messages.h) show a robot
// the same way: base_link in the building's map frame (REP-103/105), SI
// units, the covariance row-major in REP-103 order.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "server/robot_board.h"

namespace vlp::server {

// "vlp" (solved from LEDs) or "odometry" (carried forward).
const char* fix_source_name(FixSource source);

// t_ns, answered_unix_ns, source, pose, covariance (36), led_ids,
// map_version. No age: that is the reader's business (http_api adds age_s).
nlohmann::json position_fields_json(const LatestPosition& position);

// frames_answered, vlp_fixes, odometry_fixes, no_fixes, fix_rate (null
// before the first answer).
nlohmann::json answer_counts_json(const RobotAnswerCounts& counts);

// One robot as GET /api/v1/buildings/{b}/robots lists it; `now_unix_ns`
// gives its position's age_s.
nlohmann::json robot_entry_json(const RobotSnapshot& robot, std::int64_t now_unix_ns);

// Robot ids and buildings are checked printable at the handshake; anything
// else that is not UTF-8 becomes a replacement character, not an exception.
std::string dump_json(const nlohmann::json& document);

}  // namespace vlp::server
