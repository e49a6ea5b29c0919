#pragma once
// The current map of every building, shared with the sessions that position
// in it. A map is published as an immutable std::shared_ptr<const LedMap>
// with its version; robot pipelines read their building's slot before each
// frame and hand a changed map to their localizer (set_map), so an upload
// reaches every session of that building at its next frame, without a
// restart and without dropping a connection.
//
// Changes come two ways: publish() right after this server stored a map
// (admin MapPut / MapDelete), and refresh() from a periodic check of the
// store, which picks up maps written by another process (vlp-admin against
// the database, a second server).
//
// Thread safety: all members are safe to call concurrently. Slots are
// shared_ptr-held, so a pipeline keeps its slot even while the building is
// deleted (it then sees an empty map: NoFix NO_MAP).

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/expected.h"
#include "core/led_map.h"
#include "server/map_source.h"

namespace vlp::server {

struct MapSnapshot {
  std::shared_ptr<const LedMap> map;  // nullptr: the building has no map (deleted)
  std::uint64_t version = 0;
};

// One building's current map. Readers copy the snapshot under a short lock.
class BuildingMapSlot {
 public:
  MapSnapshot current() const {
    std::lock_guard lock(mutex_);
    return snapshot_;
  }
  std::uint64_t version() const {
    std::lock_guard lock(mutex_);
    return snapshot_.version;
  }
  void set(MapSnapshot snapshot) {
    std::lock_guard lock(mutex_);
    snapshot_ = std::move(snapshot);
  }

 private:
  mutable std::mutex mutex_;
  MapSnapshot snapshot_;
};

struct RefreshResult {
  std::size_t updated = 0;  // buildings whose version changed (or that appeared)
  std::size_t removed = 0;  // buildings whose map disappeared
};

class MapRegistry {
 public:
  // `source` may be null (no store: every building unknown).
  explicit MapRegistry(std::shared_ptr<MapSource> source);

  // The slot of a building with a map, or nullptr if it has none, asking the
  // source once if this registry has not seen the building yet (a map stored
  // by another process since the last refresh).
  std::shared_ptr<BuildingMapSlot> find(const std::string& building);

  // Replaces a building's map at once (after this server stored it).
  void publish(const std::string& building, std::shared_ptr<const LedMap> map, std::uint64_t version);
  // The building's map is gone; its sessions see an empty map.
  void unpublish(const std::string& building);

  // Compares the source's versions with ours and loads what changed.
  Expected<RefreshResult> refresh();

  // (building, version) of every building with a map, sorted by name.
  std::vector<std::pair<std::string, std::uint64_t>> versions() const;

  // Serialised access to the source for admin requests (the source is not
  // required to be thread-safe).
  Expected<std::vector<MapVersionInfo>> source_list();
  Expected<VersionedMap> source_get(const std::string& building);
  Expected<MapVersionInfo> source_put(const LedMap& map);
  Status source_remove(const std::string& building);
  Expected<std::optional<RobotLearning>> source_load_learning(const std::string& building,
                                                              const std::string& robot_id);
  Status source_save_learnings(std::span<const LearningRecord> records);
  Expected<storage::LoadedSurveys> source_load_surveys();
  Status source_save_surveys(std::span<const storage::SurveyCheckpointAppend> appends,
                             std::span<const std::uint64_t> dropped_survey_ids);

 private:
  std::shared_ptr<BuildingMapSlot> slot_locked(const std::string& building);

  std::shared_ptr<MapSource> source_;
  std::mutex source_mutex_;  // held around every call into source_
  mutable std::mutex mutex_;  // guards slots_
  std::map<std::string, std::shared_ptr<BuildingMapSlot>> slots_;
  std::optional<std::uint64_t> last_change_counter_;  // guarded by source_mutex_
};

}  // namespace vlp::server
