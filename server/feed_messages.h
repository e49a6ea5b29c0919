#pragma once
// The live feed's JSON messages (docs/protocol.md "Live feed"), one
// WebSocket text message each, every one with "version" (kFeedVersion) and
// "type". Positions carry the same fields as the HTTP API's
// (position_json.h): base_link in the building's map frame, SI units.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <vector>

#include "server/robot_board.h"

namespace vlp::server {

// Bumped when a message changes incompatibly; new fields do not bump it.
inline constexpr int kFeedVersion = 1;

// Who a feed message is about.
struct FeedRobot {
  std::string building;
  std::string robot_id;
  std::uint64_t session_id = 0;
};

std::string feed_position_json(const FeedRobot& robot, const LatestPosition& position);
std::string feed_session_joined_json(const FeedRobot& robot, std::int64_t connected_unix_ns);
std::string feed_session_left_json(const FeedRobot& robot, std::int64_t left_unix_ns);
// `map_version` 0: the building's map is gone (deleted).
std::string feed_map_version_json(const std::string& building, std::uint64_t map_version);
// The first message of a subscription: the building's robots as
// GET /api/v1/buildings/{b}/robots lists them.
std::string feed_snapshot_json(const std::string& building, const std::vector<RobotSnapshot>& robots,
                               std::int64_t now_unix_ns);

}  // namespace vlp::server
