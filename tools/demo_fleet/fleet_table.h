#pragma once
// The demo's terminal output: a live table of the robots, redrawn about
// once a second, and the per-robot summary at the end.

#include <cstdio>
#include <vector>

#include "tools/demo_fleet/demo_robot.h"

namespace vlp::demo {

// Redraws in place when `out` is a terminal; otherwise appends each table.
class FleetTable {
 public:
  explicit FleetTable(std::FILE* out);
  // `interval_s`: time since the previous print, for the fixes/s column.
  void print(const std::vector<RobotSnapshot>& robots, double interval_s);

 private:
  std::FILE* out_;
  bool terminal_;
  std::vector<std::uint64_t> last_positions_;
};

// count, coverage, mean/p90/max error per robot, and a fleet line.
void print_summary(std::FILE* out, const std::vector<RobotSummary>& robots);

}  // namespace vlp::demo
