#pragma once
// The SQLite map store (storage/map_store.h) as the registry's MapSource.
//
// Thread safety: MapStore serialises itself; so does this adapter.

#include <memory>

#include "server/map_source.h"
#include "storage/map_store.h"

namespace vlp::server {

class StoreMapSource final : public MapSource {
 public:
  // The store may be shared (StoreCredentialSource keeps credentials in it).
  explicit StoreMapSource(std::shared_ptr<storage::MapStore> store) : store_(std::move(store)) {}

  Expected<std::vector<MapVersionInfo>> list() override;
  Expected<VersionedMap> get(const std::string& building) override;
  Expected<MapVersionInfo> put(const LedMap& map) override;
  Status remove(const std::string& building) override;
  std::optional<std::uint64_t> change_counter() override;
  Expected<std::optional<RobotLearning>> load_learning(const std::string& building,
                                                       const std::string& robot_id) override;
  Status save_learnings(std::span<const LearningRecord> records) override;
  Expected<storage::LoadedSurveys> load_surveys() override { return store_->load_survey_checkpoints(); }
  Status save_surveys(std::span<const storage::SurveyCheckpointAppend> appends,
                      std::span<const std::uint64_t> dropped_survey_ids) override {
    return store_->write_survey_checkpoints(appends, dropped_survey_ids);
  }

 private:
  std::shared_ptr<storage::MapStore> store_;
};

}  // namespace vlp::server
