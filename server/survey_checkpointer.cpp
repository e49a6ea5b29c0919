#include "server/survey_checkpointer.h"

#include <optional>

#include <spdlog/spdlog.h>

namespace vlp::server {

Expected<SurveyFlushStats> SurveyCheckpointer::flush() {
  std::lock_guard lock(flush_mutex_);
  SurveyCheckpointWork work = surveys_.checkpoint_work();
  std::vector<storage::SurveyCheckpointAppend> appends;
  std::vector<std::shared_ptr<SurveyState>> written;
  SurveyFlushStats stats;
  for (const std::shared_ptr<SurveyState>& survey : work.surveys) {
    std::optional<storage::SurveyCheckpointAppend> batch = survey->checkpoint_batch();
    if (!batch) continue;
    stats.poses += batch->poses.size();
    stats.frames += batch->frames.size();
    appends.push_back(std::move(*batch));
    written.push_back(survey);
  }
  stats.surveys = appends.size();
  stats.dropped = work.ended_ids.size();
  if (const SurveyBudget* budget = surveys_.environment().budget) {
    metrics_.survey_memory_bytes.store(budget->used_bytes(), std::memory_order_relaxed);
  }
  if (appends.empty() && work.ended_ids.empty()) return stats;
  if (Status s = maps_.source_save_surveys(appends, work.ended_ids); !s) {
    surveys_.requeue_ended(work.ended_ids);
    metrics_.survey_checkpoint_failures.fetch_add(1, std::memory_order_relaxed);
    return s.error();
  }
  for (std::size_t i = 0; i < written.size(); ++i) written[i]->checkpoint_committed(appends[i]);
  metrics_.survey_checkpoint_flushes.fetch_add(1, std::memory_order_relaxed);
  return stats;
}

Expected<SurveyRestoreStats> SurveyCheckpointer::restore(std::int64_t now_unix_ns, std::int64_t idle_ns) {
  std::lock_guard lock(flush_mutex_);
  Expected<storage::LoadedSurveys> loaded = maps_.source_load_surveys();
  if (!loaded) return loaded.error();
  SurveyRestoreStats stats;
  stats.refused = std::move(loaded->refused);
  std::vector<std::uint64_t> expired;
  for (const storage::StoredSurvey& stored : loaded->surveys) {
    const storage::SurveyCheckpointHeader& h = stored.header;
    surveys_.ids_after(h.survey_id);
    if (now_unix_ns - stored.last_input_unix_ns >= idle_ns) {
      spdlog::info("survey of '{}' (robot '{}', {} frames, {} SLAM poses) had no input for {} s: closed, its "
                   "checkpoint dropped",
                   h.building, h.robot_id, stored.frames.size(), stored.poses.size(),
                   (now_unix_ns - stored.last_input_unix_ns) / 1'000'000'000);
      expired.push_back(h.survey_id);
      continue;
    }
    Expected<std::shared_ptr<SurveyState>> survey = SurveyState::restore(stored, surveys_.environment());
    if (!survey) {
      stats.refused.push_back("survey " + std::to_string(h.survey_id) + " of '" + h.building +
                              "': " + survey.error().message);
      continue;
    }
    if (!surveys_.adopt(*survey)) {
      stats.refused.push_back("survey " + std::to_string(h.survey_id) + " of '" + h.building +
                              "': no free survey slot, or the building has another survey");
      continue;
    }
    ++stats.restored;
    spdlog::info("survey of '{}' resumed from its checkpoint: robot '{}', {} frames, {} SLAM poses", h.building,
                 h.robot_id, stored.frames.size(), stored.poses.size());
  }
  stats.expired = expired.size();
  if (!expired.empty()) {
    if (Status s = maps_.source_save_surveys({}, expired); !s) {
      // Dropped by a later flush instead.
      surveys_.requeue_ended(expired);
      spdlog::warn("{} expired survey checkpoints were not dropped yet: {}", expired.size(), s.error().message);
    }
  }
  metrics_.surveys_restored.fetch_add(stats.restored, std::memory_order_relaxed);
  metrics_.surveys_expired.fetch_add(stats.expired, std::memory_order_relaxed);
  return stats;
}

}  // namespace vlp::server
