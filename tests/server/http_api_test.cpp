// The JSON API's documents from fixed snapshots.
#include "server/http_api.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "recording/map_file.h"

namespace vlp::server {
namespace {

using nlohmann::json;

RobotSnapshot robot(std::string building, std::string id, std::uint64_t session, bool open) {
  RobotSnapshot r;
  r.building = std::move(building);
  r.robot_id = std::move(id);
  r.session_id = session;
  r.session_open = open;
  r.connected_unix_ns = 1'000'000'000;
  return r;
}

TEST(HttpApi, BuildingsWithTheirMapsAndConnectedRobots) {
  const std::vector<MapVersionInfo> catalogue = {{"a", 3, 12, 555}, {"b", 1, 4, 777}};
  const json doc = json::parse(buildings_json(
      catalogue, {robot("a", "r1", 1, true), robot("a", "r2", 2, false), robot("a", "r3", 3, true)}));
  ASSERT_EQ(doc["buildings"].size(), 2u);
  EXPECT_EQ(doc["buildings"][0],
            json({{"building", "a"}, {"map_version", 3}, {"led_count", 12}, {"map_updated_unix_ns", 555},
                  {"robots_connected", 2}}));
  EXPECT_EQ(doc["buildings"][1]["robots_connected"], 0);
}

TEST(HttpApi, TheMapIsAMapFileWithItsVersion) {
  LedMap map;
  map.building = "lab-a";
  map.leds.push_back({7, 1565.5, Eigen::Vector3d(1.25, -2.5, 2.75), 0.15});
  map.leds.push_back({9, 2100.0, Eigen::Vector3d(4.0, 0.5, 2.75), 0.2});
  const std::string text = building_map_json("lab-a", map, 4);
  const json doc = json::parse(text);
  EXPECT_EQ(doc["map_version"], 4);
  EXPECT_EQ(doc["frame_id"], "map");
  EXPECT_EQ(doc["leds"][0], json({{"id", 7}, {"frequency_hz", 1565.5}, {"x", 1.25}, {"y", -2.5}, {"z", 2.75},
                                  {"diameter_m", 0.15}}));
  // What the API gives can be uploaded again as it is.
  Expected<LedMap> again = parse_map_json(text, "api");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->leds.size(), 2u);
  EXPECT_EQ(again->leds[1].id, 9u);
}

TEST(HttpApi, SessionsWithTheirAnswerCounts) {
  v1::SessionInfo positioning;
  positioning.set_session_id("5");
  positioning.set_robot_id("r1");
  positioning.set_building("a");
  positioning.set_mode(v1::SESSION_MODE_POSITIONING);
  positioning.set_connected_unix_ns(1'000'000'000);
  positioning.set_frames_received(12);
  v1::SessionInfo survey;
  survey.set_session_id("6");
  survey.set_robot_id("s1");
  survey.set_mode(v1::SESSION_MODE_SURVEY);
  RobotSnapshot r = robot("a", "r1", 5, true);
  r.counts = {8, 1, 1};
  const json doc = json::parse(sessions_json({positioning, survey}, {r}, 3'500'000'000));
  ASSERT_EQ(doc["sessions"].size(), 2u);
  const json& p = doc["sessions"][0];
  EXPECT_EQ(p["robot_id"], "r1");
  EXPECT_EQ(p["mode"], "positioning");
  EXPECT_EQ(p["frames_received"], 12);
  EXPECT_EQ(p["frames_answered"], 10);
  EXPECT_EQ(p["vlp_fixes"], 8);
  EXPECT_DOUBLE_EQ(p["fix_rate"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(p["connected_s"].get<double>(), 2.5);
  const json& s = doc["sessions"][1];
  EXPECT_EQ(s["mode"], "survey");
  EXPECT_TRUE(s["fix_rate"].is_null()) << "nothing answered yet";
}

TEST(HttpApi, RobotsWithTheirLatestPositionInTheMapFrame) {
  RobotSnapshot r = robot("a", "r1", 5, true);
  r.counts = {3, 0, 1};
  LatestPosition p;
  p.t_ns = 123456789;
  p.fix.pose = {1.5, -0.25, 0.0, 0.5};
  p.fix.covariance = Covariance6::Identity() * 1e-4;
  p.fix.covariance(5, 5) = 2e-3;
  p.fix.source = FixSource::kVlp;
  p.fix.led_ids = {4, 11};
  p.map_version = 2;
  p.answered_unix_ns = 2'000'000'000;
  r.latest = p;
  RobotSnapshot silent = robot("a", "r2", 6, false);
  const json doc = json::parse(building_robots_json("a", {r, silent}, 2'250'000'000));
  EXPECT_EQ(doc["building"], "a");
  EXPECT_EQ(doc["frame_id"], "map");
  const json& first = doc["robots"][0];
  EXPECT_EQ(first["robot_id"], "r1");
  EXPECT_EQ(first["session_open"], true);
  const json& pos = first["position"];
  EXPECT_EQ(pos["t_ns"], 123456789);
  EXPECT_EQ(pos["source"], "vlp");
  EXPECT_EQ(pos["pose"], json({{"x_m", 1.5}, {"y_m", -0.25}, {"z_m", 0.0}, {"yaw_rad", 0.5}}));
  EXPECT_EQ(pos["led_ids"], json({4, 11}));
  EXPECT_DOUBLE_EQ(pos["age_s"].get<double>(), 0.25);
  ASSERT_EQ(pos["covariance"].size(), 36u);
  EXPECT_DOUBLE_EQ(pos["covariance"][0].get<double>(), 1e-4);
  EXPECT_DOUBLE_EQ(pos["covariance"][35].get<double>(), 2e-3) << "row-major, REP-103 order: yaw last";
  EXPECT_EQ(pos["map_version"], 2);
  EXPECT_TRUE(doc["robots"][1]["position"].is_null());
  EXPECT_EQ(doc["robots"][1]["session_open"], false);
}

TEST(HttpApi, Readiness) {
  Readiness r;
  r.maps = {true, true, ""};
  r.buildings = 2;
  EXPECT_TRUE(r.ready());
  json doc = json::parse(readiness_json(r));
  EXPECT_EQ(doc["status"], "ready");
  EXPECT_EQ(doc["buildings"], 2);

  r.draining = true;
  EXPECT_FALSE(r.ready());
  doc = json::parse(readiness_json(r));
  EXPECT_EQ(doc["error"]["code"], 503);
  EXPECT_NE(doc["error"]["message"].get<std::string>().find("draining"), std::string::npos);
  EXPECT_EQ(doc["checks"]["draining"], true);

  r.draining = false;
  r.maps = {true, false, "maps.db: disk I/O error"};
  doc = json::parse(readiness_json(r));
  EXPECT_NE(doc["error"]["message"].get<std::string>().find("disk I/O error"), std::string::npos);
  EXPECT_EQ(doc["checks"]["store"], "failing");

  r.maps = {};
  EXPECT_FALSE(r.ready()) << "before the first map check";
}

}  // namespace
}  // namespace vlp::server
