#include "server/building_counters.h"

#include <map>

#include "server/prometheus_text.h"

namespace vlp::server {

void render_building_counts(const std::vector<std::string>& known, const std::vector<BuildingCountsRow>& counted,
                            std::string& out) {
  std::map<std::string, BuildingCountsRow> rows;
  for (const std::string& building : known) rows[building].building = building;
  for (const BuildingCountsRow& row : counted) rows[row.building] = row;
  prometheus_header(out, "vlp_building_positions_total", "counter", "Positions sent, by building.");
  for (const auto& [building, row] : rows) {
    prometheus_sample(out, "vlp_building_positions_total", prometheus_label("building", building), row.positions);
  }
  prometheus_header(out, "vlp_building_no_fix_total", "counter", "NoFix answers to positioning frames, by building.");
  for (const auto& [building, row] : rows) {
    prometheus_sample(out, "vlp_building_no_fix_total", prometheus_label("building", building), row.no_fixes);
  }
}

}  // namespace vlp::server
