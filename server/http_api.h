#pragma once
// The JSON documents of the read-only HTTP API (docs/server.md "HTTP"),
// rendered from plain snapshots of the server's state, so that tests give
// them fixed values. Positions are base_link in the building's map frame
// (REP-103/105) in SI units; times are nanoseconds, capture stamps on the
// robot's clock and everything else on the server's (CLOCK_REALTIME).
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <vector>

#include "server/map_registry.h"
#include "server/map_source.h"
#include "server/robot_board.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

// GET /api/v1/buildings: every building with a map, and how many robots
// position in it now.
std::string buildings_json(const std::vector<MapVersionInfo>& catalogue, const std::vector<RobotSnapshot>& robots);

// GET /api/v1/buildings/{b}/map: the map file's format (recording/map_file.h,
// so the answer can be uploaded again) with its version and frame.
std::string building_map_json(const std::string& building, const LedMap& map, std::uint64_t version);

// GET /api/v1/sessions: the live sessions; positioning sessions with their
// answer counts from the robot board (matched by session id).
std::string sessions_json(const std::vector<v1::SessionInfo>& sessions, const std::vector<RobotSnapshot>& robots,
                          std::int64_t now_unix_ns);

// GET /api/v1/buildings/{b}/robots: each robot's latest position.
std::string building_robots_json(const std::string& building, const std::vector<RobotSnapshot>& robots,
                                 std::int64_t now_unix_ns);

// GET /readyz: ready when the store answers, the maps are known and the
// server is not draining.
struct Readiness {
  MapRegistry::Health maps;
  std::size_t buildings = 0;
  bool draining = false;
  bool ready() const { return maps.checked && maps.last_ok && !draining; }
  std::string reason() const;  // why not ready; empty when ready
};
std::string readiness_json(const Readiness& readiness);

// GET /healthz.
std::string health_json();

}  // namespace vlp::server
