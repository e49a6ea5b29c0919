#include "server/http_api.h"

#include <map>

#include <nlohmann/json.hpp>

#include "server/http_response.h"
#include "server/position_json.h"

namespace vlp::server {
namespace {

using nlohmann::json;

double seconds_between(std::int64_t from_ns, std::int64_t to_ns) { return static_cast<double>(to_ns - from_ns) * 1e-9; }

std::string dump(const json& document) { return dump_json(document); }

std::string mode_name(v1::SessionMode mode) {
  return mode == v1::SESSION_MODE_SURVEY ? "survey" : "positioning";
}

}  // namespace

std::string buildings_json(const std::vector<MapVersionInfo>& catalogue, const std::vector<RobotSnapshot>& robots) {
  std::map<std::string, std::uint64_t> connected;
  for (const RobotSnapshot& r : robots) {
    if (r.session_open) ++connected[r.building];
  }
  json list = json::array();
  for (const MapVersionInfo& info : catalogue) {
    const auto it = connected.find(info.building);
    list.push_back({{"building", info.building},
                    {"map_version", info.version},
                    {"led_count", info.led_count},
                    {"map_updated_unix_ns", info.updated_unix_ns},
                    {"robots_connected", it == connected.end() ? 0 : it->second}});
  }
  return dump({{"buildings", std::move(list)}});
}

std::string building_map_json(const std::string& building, const LedMap& map, std::uint64_t version) {
  json leds = json::array();
  for (const Led& led : map.leds) {
    leds.push_back({{"id", led.id},
                    {"frequency_hz", led.frequency_hz},
                    {"x", led.position_m.x()},
                    {"y", led.position_m.y()},
                    {"z", led.position_m.z()},
                    {"diameter_m", led.diameter_m}});
  }
  return dump({{"format", "vlp-map"},
               {"version", 1},
               {"building", building},
               {"map_version", version},
               {"frame_id", "map"},
               {"leds", std::move(leds)}});
}

std::string sessions_json(const std::vector<v1::SessionInfo>& sessions, const std::vector<RobotSnapshot>& robots,
                          std::int64_t now_unix_ns) {
  std::map<std::string, const RobotSnapshot*> by_session;
  for (const RobotSnapshot& r : robots) {
    if (r.session_open) by_session[std::to_string(r.session_id)] = &r;
  }
  json list = json::array();
  for (const v1::SessionInfo& s : sessions) {
    json entry = {{"session_id", s.session_id()},
                  {"robot_id", s.robot_id()},
                  {"building", s.building()},
                  {"mode", mode_name(s.mode())},
                  {"peer", s.peer()},
                  {"connected_unix_ns", s.connected_unix_ns()},
                  {"connected_s", seconds_between(s.connected_unix_ns(), now_unix_ns)},
                  {"frames_received", s.frames_received()},
                  {"frames_dropped", s.frames_dropped()},
                  {"map_version", s.map_version()}};
    const auto it = by_session.find(s.session_id());
    entry.update(answer_counts_json(it == by_session.end() ? RobotAnswerCounts{} : it->second->counts));
    list.push_back(std::move(entry));
  }
  return dump({{"sessions", std::move(list)}});
}

std::string building_robots_json(const std::string& building, const std::vector<RobotSnapshot>& robots,
                                 std::int64_t now_unix_ns) {
  json list = json::array();
  for (const RobotSnapshot& r : robots) list.push_back(robot_entry_json(r, now_unix_ns));
  return dump({{"building", building}, {"frame_id", "map"}, {"robots", std::move(list)}});
}

std::string Readiness::reason() const {
  if (draining) return "the server is draining (shutting down)";
  if (!maps.checked) return "the map store has not been read yet";
  if (!maps.last_ok) return "the map store cannot be read: " + maps.last_error;
  return {};
}

std::string readiness_json(const Readiness& readiness) {
  const json checks = {{"store", readiness.maps.last_ok ? "ok" : "failing"},
                       {"maps", readiness.maps.checked ? "loaded" : "not loaded"},
                       {"draining", readiness.draining}};
  if (readiness.ready()) return dump({{"status", "ready"}, {"buildings", readiness.buildings}, {"checks", checks}});
  json document = json::parse(error_json(HttpStatus::service_unavailable, "not ready: " + readiness.reason()));
  document["checks"] = checks;
  return dump(document);
}

std::string health_json() { return R"({"status":"ok"})"; }

}  // namespace vlp::server
