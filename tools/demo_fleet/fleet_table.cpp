#include "tools/demo_fleet/fleet_table.h"

#include <unistd.h>

#include <cmath>
#include <numbers>
#include <string>

#include "evaluation/error_stats.h"

namespace vlp::demo {

namespace {

std::string led_list(const std::vector<std::uint32_t>& ids) {
  std::string out;
  for (std::uint32_t id : ids) out += (out.empty() ? "" : ",") + std::to_string(id);
  return out.empty() ? "-" : out;
}

}  // namespace

FleetTable::FleetTable(std::FILE* out) : out_(out), terminal_(::isatty(::fileno(out)) != 0) {}

void FleetTable::print(const std::vector<RobotSnapshot>& robots, double interval_s) {
  if (terminal_) std::fputs("\033[H\033[J", out_);  // home, clear: redraw in place
  std::fprintf(out_, "%-10s %-12s %7s %8s %8s %7s %-6s %-8s %8s %7s\n", "robot", "state", "t_s", "x_m", "y_m",
               "yaw_deg", "source", "leds", "err_cm", "fix/s");
  last_positions_.resize(robots.size(), 0);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotSnapshot& r = robots[i];
    const double rate = interval_s > 0.0 ? static_cast<double>(r.positions - last_positions_[i]) / interval_s : 0.0;
    last_positions_[i] = r.positions;
    if (!r.last) {
      std::fprintf(out_, "%-10s %-12s %7.1f %8s %8s %7s %-6s %-8s %8s %7.1f\n", r.robot_id.c_str(),
                   sdk::to_string(r.state), r.t_s, "-", "-", "-", "-", "-", "-", rate);
      continue;
    }
    const sdk::Position& p = *r.last;
    char error[16] = "-";
    if (r.last_error_m) std::snprintf(error, sizeof error, "%.1f", *r.last_error_m * 100.0);
    std::fprintf(out_, "%-10s %-12s %7.1f %8.3f %8.3f %7.1f %-6s %-8s %8s %7.1f\n", r.robot_id.c_str(),
                 sdk::to_string(r.state), r.t_s, p.x_m, p.y_m, p.yaw_rad * 180.0 / std::numbers::pi,
                 sdk::to_string(p.source), led_list(p.led_ids).c_str(), error, rate);
  }
  for (const RobotSnapshot& r : robots) {
    if (r.state != sdk::ConnectionState::kConnected && !r.state_message.empty()) {
      std::fprintf(out_, "  %s: %s\n", r.robot_id.c_str(), r.state_message.c_str());
    }
  }
  std::fflush(out_);
}

void print_summary(std::FILE* out, const std::vector<RobotSummary>& robots) {
  std::fprintf(out, "\nsummary (error = horizontal distance to truth at the frame's time)\n");
  std::fprintf(out, "%-10s %7s %9s %7s %9s %8s %9s %8s %8s\n", "robot", "frames", "positions", "vlp", "coverage",
               "dropped", "mean_cm", "p90_cm", "max_cm");
  std::vector<double> all;
  std::uint64_t frames = 0, positions = 0, vlp = 0, dropped = 0;
  const auto row = [out](const std::string& name, std::uint64_t f, std::uint64_t p, std::uint64_t v, std::uint64_t d,
                         const std::vector<double>& errors) {
    const evaluation::ErrorStats e = evaluation::summarize(errors);
    const double coverage = f != 0 ? 100.0 * static_cast<double>(p) / static_cast<double>(f) : 0.0;
    std::fprintf(out, "%-10s %7llu %9llu %7llu %8.1f%% %8llu %9.1f %8.1f %8.1f\n", name.c_str(),
                 static_cast<unsigned long long>(f), static_cast<unsigned long long>(p),
                 static_cast<unsigned long long>(v), coverage, static_cast<unsigned long long>(d), e.mean * 100.0,
                 e.p90 * 100.0, e.max * 100.0);
  };
  for (const RobotSummary& r : robots) {
    row(r.robot_id, r.frames, r.positions, r.vlp_fixes, r.dropped, r.errors_m);
    all.insert(all.end(), r.errors_m.begin(), r.errors_m.end());
    frames += r.frames;
    positions += r.positions;
    vlp += r.vlp_fixes;
    dropped += r.dropped;
  }
  if (robots.size() > 1) row("fleet", frames, positions, vlp, dropped, all);
  std::fflush(out);
}

}  // namespace vlp::demo
