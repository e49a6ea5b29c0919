#pragma once
// Where the server's maps come from. The registry (map_registry.h) only needs
// "which buildings, at which version" and "the map of one building"; the
// SQLite store (storage/map_store.h, via store_map_source.h) provides them in
// production and a fake does in tests.
//
// Thread safety: implementations must be safe to call from any one thread at
// a time; the registry serialises its calls.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/expected.h"
#include "core/led_map.h"
#include "core/robot_localizer.h"
#include "server/learning_saver.h"
#include "storage/survey_checkpoint.h"

namespace vlp::server {

struct MapVersionInfo {
  std::string building;
  std::uint64_t version = 0;
  std::uint32_t led_count = 0;
  std::int64_t updated_unix_ns = 0;
};

struct VersionedMap {
  LedMap map;
  std::uint64_t version = 0;
};

class MapSource {
 public:
  virtual ~MapSource() = default;
  // Every building with a current map.
  virtual Expected<std::vector<MapVersionInfo>> list() = 0;
  // kNotFound if the building has no map.
  virtual Expected<VersionedMap> get(const std::string& building) = 0;
  // Validates and stores a map; returns the new version.
  virtual Expected<MapVersionInfo> put(const LedMap& map) = 0;
  // kNotFound if there was none.
  virtual Status remove(const std::string& building) = 0;
  // A number that moves whenever any process changed any map; nullopt if
  // the source cannot tell (the registry then compares every version).
  virtual std::optional<std::uint64_t> change_counter() { return std::nullopt; }
  // What a robot's localizer learnt about it (its mount, its yaw sensor),
  // kept across its sessions and server restarts where the source can store
  // it. The defaults keep nothing: every session starts afresh.
  virtual Expected<std::optional<RobotLearning>> load_learning(const std::string& building,
                                                               const std::string& robot_id) {
    (void)building;
    (void)robot_id;
    return std::optional<RobotLearning>();
  }
  // Stores the learnings of several robots at once (one transaction).
  virtual Status save_learnings(std::span<const LearningRecord> records) {
    (void)records;
    return Status::Ok();
  }
  // Checkpoints of the surveys in progress (survey_checkpointer.h): every
  // append and drop of one call in one transaction. The defaults keep
  // nothing: a restart loses the surveys.
  virtual Expected<storage::LoadedSurveys> load_surveys() { return storage::LoadedSurveys{}; }
  virtual Status save_surveys(std::span<const storage::SurveyCheckpointAppend> appends,
                              std::span<const std::uint64_t> dropped_survey_ids) {
    (void)appends;
    (void)dropped_survey_ids;
    return Status::Ok();
  }
};

}  // namespace vlp::server
