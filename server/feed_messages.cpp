#include "server/feed_messages.h"

#include "server/position_json.h"

namespace vlp::server {
namespace {

using nlohmann::json;

json header(const char* type, const std::string& building) {
  return {{"version", kFeedVersion}, {"type", type}, {"building", building}};
}

json about(const char* type, const FeedRobot& robot) {
  json message = header(type, robot.building);
  message["robot_id"] = robot.robot_id;
  // A string, as in the HTTP API: 64-bit ids lose digits as JavaScript numbers.
  message["session_id"] = std::to_string(robot.session_id);
  return message;
}

}  // namespace

std::string feed_position_json(const FeedRobot& robot, const LatestPosition& position) {
  json message = about("position", robot);
  message.update(position_fields_json(position));
  return dump_json(message);
}

std::string feed_session_joined_json(const FeedRobot& robot, std::int64_t connected_unix_ns) {
  json message = about("session_joined", robot);
  message["connected_unix_ns"] = connected_unix_ns;
  return dump_json(message);
}

std::string feed_session_left_json(const FeedRobot& robot, std::int64_t left_unix_ns) {
  json message = about("session_left", robot);
  message["left_unix_ns"] = left_unix_ns;
  return dump_json(message);
}

std::string feed_map_version_json(const std::string& building, std::uint64_t map_version) {
  json message = header("map_version", building);
  message["map_version"] = map_version;
  return dump_json(message);
}

std::string feed_snapshot_json(const std::string& building, const std::vector<RobotSnapshot>& robots,
                               std::int64_t now_unix_ns) {
  json message = header("snapshot", building);
  message["frame_id"] = "map";
  message["server_unix_ns"] = now_unix_ns;
  json list = json::array();
  for (const RobotSnapshot& r : robots) list.push_back(robot_entry_json(r, now_unix_ns));
  message["robots"] = std::move(list);
  return dump_json(message);
}

}  // namespace vlp::server
