#include "server/store_map_source.h"

#include <spdlog/spdlog.h>

namespace vlp::server {
namespace {

MapVersionInfo info_of(const storage::MapSummary& s) {
  return MapVersionInfo{s.building, s.version, static_cast<std::uint32_t>(s.led_count), s.updated_unix_ns};
}

}  // namespace

Expected<std::vector<MapVersionInfo>> StoreMapSource::list() {
  Expected<std::vector<storage::MapSummary>> maps = store_->list_maps();
  if (!maps) return maps.error();
  std::vector<MapVersionInfo> out;
  out.reserve(maps->size());
  for (const auto& s : *maps) out.push_back(info_of(s));
  return out;
}

Expected<VersionedMap> StoreMapSource::get(const std::string& building) {
  Expected<storage::VersionedMap> map = store_->get_map(building);
  if (!map) return map.error();
  return VersionedMap{std::move(map->map), map->version};
}

Expected<MapVersionInfo> StoreMapSource::put(const LedMap& map) {
  Expected<storage::MapSummary> stored = store_->put_map(map);
  if (!stored) return stored.error();
  return info_of(*stored);
}

Status StoreMapSource::remove(const std::string& building) { return store_->delete_map(building); }

std::optional<std::uint64_t> StoreMapSource::change_counter() {
  Expected<std::uint64_t> counter = store_->change_counter();
  if (!counter) {
    spdlog::warn("map store change counter unreadable: {}", counter.error().message);
    return std::nullopt;
  }
  return *counter;
}

Expected<std::optional<RobotLearning>> StoreMapSource::load_learning(const std::string& building,
                                                                     const std::string& robot_id) {
  return store_->get_robot_learning(building, robot_id);
}

Status StoreMapSource::save_learnings(std::span<const LearningRecord> records) {
  std::vector<storage::RobotLearningRow> rows;
  rows.reserve(records.size());
  for (const LearningRecord& r : records) rows.push_back(storage::RobotLearningRow{r.building, r.robot_id, r.learning});
  return store_->put_robot_learnings(rows);
}

}  // namespace vlp::server
