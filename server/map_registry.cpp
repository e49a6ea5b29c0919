#include "server/map_registry.h"

#include <set>

namespace vlp::server {

MapRegistry::MapRegistry(std::shared_ptr<MapSource> source) : source_(std::move(source)) {}

std::shared_ptr<BuildingMapSlot> MapRegistry::slot_locked(const std::string& building) {
  auto& slot = slots_[building];
  if (!slot) slot = std::make_shared<BuildingMapSlot>();
  return slot;
}

std::shared_ptr<BuildingMapSlot> MapRegistry::find(const std::string& building) {
  {
    std::lock_guard lock(mutex_);
    const auto it = slots_.find(building);
    if (it != slots_.end() && it->second->current().map) return it->second;
  }
  // Not known (or deleted): the store may have it by now.
  Expected<VersionedMap> loaded = source_get(building);
  if (!loaded) return nullptr;
  auto map = std::make_shared<const LedMap>(std::move(loaded->map));
  std::lock_guard lock(mutex_);
  auto slot = slot_locked(building);
  // A concurrent publish may have set a newer version meanwhile.
  if (slot->version() < loaded->version || !slot->current().map) slot->set({std::move(map), loaded->version});
  return slot;
}

void MapRegistry::publish(const std::string& building, std::shared_ptr<const LedMap> map, std::uint64_t version) {
  std::lock_guard lock(mutex_);
  slot_locked(building)->set({std::move(map), version});
}

void MapRegistry::unpublish(const std::string& building) {
  std::lock_guard lock(mutex_);
  const auto it = slots_.find(building);
  if (it != slots_.end()) it->second->set({nullptr, 0});
}

Expected<RefreshResult> MapRegistry::refresh() {
  if (source_) {
    // One cheap read when nothing changed, which is almost always.
    std::lock_guard lock(source_mutex_);
    const std::optional<std::uint64_t> counter = source_->change_counter();
    if (counter && last_change_counter_ == counter) return RefreshResult{};
    last_change_counter_ = counter;
  }
  Expected<std::vector<MapVersionInfo>> listed = source_list();
  if (!listed) return listed.error();
  RefreshResult result;
  std::set<std::string> present;
  for (const MapVersionInfo& info : *listed) {
    present.insert(info.building);
    {
      std::lock_guard lock(mutex_);
      const auto it = slots_.find(info.building);
      // Only buildings someone positions in (or did) are kept loaded; others
      // load on their first Hello (find).
      if (it == slots_.end()) continue;
      const MapSnapshot current = it->second->current();
      if (current.map && current.version == info.version) continue;
    }
    Expected<VersionedMap> loaded = source_get(info.building);
    if (!loaded) continue;  // deleted between list and get: the next refresh sees it
    publish(info.building, std::make_shared<const LedMap>(std::move(loaded->map)), loaded->version);
    ++result.updated;
  }
  std::lock_guard lock(mutex_);
  for (auto& [building, slot] : slots_) {
    if (!present.contains(building) && slot->current().map) {
      slot->set({nullptr, 0});
      ++result.removed;
    }
  }
  return result;
}

std::vector<std::pair<std::string, std::uint64_t>> MapRegistry::versions() const {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  std::lock_guard lock(mutex_);
  for (const auto& [building, slot] : slots_) {
    const MapSnapshot snapshot = slot->current();
    if (snapshot.map) out.emplace_back(building, snapshot.version);
  }
  return out;
}

Expected<std::vector<MapVersionInfo>> MapRegistry::source_list() {
  if (!source_) return std::vector<MapVersionInfo>{};
  std::lock_guard lock(source_mutex_);
  return source_->list();
}

Expected<VersionedMap> MapRegistry::source_get(const std::string& building) {
  if (!source_) return make_error(ErrorCode::kNotFound, "no map store: building '" + building + "' is unknown");
  std::lock_guard lock(source_mutex_);
  return source_->get(building);
}

Expected<MapVersionInfo> MapRegistry::source_put(const LedMap& map) {
  if (!source_) return make_error(ErrorCode::kInternal, "no map store configured");
  std::lock_guard lock(source_mutex_);
  return source_->put(map);
}

Status MapRegistry::source_remove(const std::string& building) {
  if (!source_) return make_error(ErrorCode::kNotFound, "no map store: building '" + building + "' is unknown");
  std::lock_guard lock(source_mutex_);
  return source_->remove(building);
}

Expected<std::optional<RobotLearning>> MapRegistry::source_load_learning(const std::string& building,
                                                                        const std::string& robot_id) {
  if (!source_) return std::optional<RobotLearning>();
  std::lock_guard lock(source_mutex_);
  return source_->load_learning(building, robot_id);
}

Status MapRegistry::source_save_learnings(std::span<const LearningRecord> records) {
  if (!source_ || records.empty()) return Status::Ok();
  std::lock_guard lock(source_mutex_);
  return source_->save_learnings(records);
}

Expected<storage::LoadedSurveys> MapRegistry::source_load_surveys() {
  if (!source_) return storage::LoadedSurveys{};
  std::lock_guard lock(source_mutex_);
  return source_->load_surveys();
}

Status MapRegistry::source_save_surveys(std::span<const storage::SurveyCheckpointAppend> appends,
                                        std::span<const std::uint64_t> dropped_survey_ids) {
  if (!source_ || (appends.empty() && dropped_survey_ids.empty())) return Status::Ok();
  std::lock_guard lock(source_mutex_);
  return source_->save_surveys(appends, dropped_survey_ids);
}

}  // namespace vlp::server
