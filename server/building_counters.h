#pragma once
// Positions and NoFix answers counted per building, for /metrics
// (vlp_building_positions_total, vlp_building_no_fix_total). A session
// takes its building's counters once, when it starts positioning, and its
// answers bump two relaxed atomics, no lock and no lookup per answer.
//
// Bounded: only buildings with a map get positioning sessions, so there are
// at most as many entries as the store has buildings.
//
// Thread safety: all members are safe to call concurrently.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vlp::server {

struct BuildingAnswerCounts {
  std::atomic<std::uint64_t> positions{0};
  std::atomic<std::uint64_t> no_fixes{0};
};

struct BuildingCountsRow {
  std::string building;
  std::uint64_t positions = 0;
  std::uint64_t no_fixes = 0;
};

// Appends vlp_building_positions_total and vlp_building_no_fix_total: every
// building of `known` (those with a map) at 0 until its first answer, and
// every counted one.
void render_building_counts(const std::vector<std::string>& known, const std::vector<BuildingCountsRow>& counted,
                            std::string& out);

class BuildingCounters {
 public:
  std::shared_ptr<BuildingAnswerCounts> of(const std::string& building) {
    std::lock_guard lock(mutex_);
    auto& counts = counts_[building];
    if (!counts) counts = std::make_shared<BuildingAnswerCounts>();
    return counts;
  }
  // Sorted by building.
  std::vector<BuildingCountsRow> rows() const {
    std::vector<BuildingCountsRow> out;
    std::lock_guard lock(mutex_);
    for (const auto& [building, counts] : counts_) {
      out.push_back({building, counts->positions.load(std::memory_order_relaxed),
                     counts->no_fixes.load(std::memory_order_relaxed)});
    }
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<BuildingAnswerCounts>> counts_;  // guarded by mutex_
};

}  // namespace vlp::server
