// vlp-admin plan-frequencies: LED frequencies for a new installation, each
// period a whole number of sensor rows (core/frequency_planner.h), so that
// installers can program their LED drivers. Runs locally; no server.
#include <cstddef>
#include <string>

#include <CLI/CLI.hpp>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "admin/text_table.h"
#include "core/frequency_planner.h"

namespace vlp::admin {
namespace {

struct PlanOptions {
  double line_time_s = 0.0;
  std::size_t count = 0;
  double min_hz = 0.0;
  double max_hz = 0.0;
};

int plan(CommandContext& ctx, const PlanOptions& o) {
  Expected<FrequencyPlan> result = plan_frequencies(o.count, o.min_hz, o.max_hz, o.line_time_s);
  if (!result.ok()) {
    ctx.err << "vlp-admin: plan-frequencies: " << result.error().message << "\n";
    return kExitUsage;
  }
  const FrequencyPlan& p = *result;
  using A = Table::Align;
  Table table({{"#", A::kRight}, {"ROWS/PERIOD", A::kRight}, {"PERIOD (us)", A::kRight}, {"FREQUENCY (Hz)", A::kRight}});
  for (std::size_t i = 0; i < p.frequencies_hz.size(); ++i) {
    const double period_us = p.period_rows[i] * p.line_time_s * 1e6;
    table.add_row({std::to_string(i + 1), std::to_string(p.period_rows[i]), format_fixed(period_us, 3),
                   format_fixed(p.frequencies_hz[i], 2)});
  }
  table.print(ctx.out);
  ctx.out << "line time " << format_fixed(p.line_time_s * 1e6, 3) << " us; minimum separation "
          << p.min_separation_rows << " rows, " << format_fixed(p.min_separation_hz, 2) << " Hz\n";
  if (Expected<double> tolerance = separating_tolerance_hz(p); tolerance.ok()) {
    ctx.out << "a decoder tolerance below +-" << format_fixed(*tolerance, 2) << " Hz tells every pair apart\n";
  }
  return kExitOk;
}

}  // namespace

void register_plan_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan-frequencies", "frequencies whose periods are whole multiples of the camera's line time, spread apart");
  cmd->add_option("--line-time-s", o->line_time_s, "camera line time in seconds, e.g. 2.9e-5")->required();
  cmd->add_option("--count", o->count, "number of frequencies (LEDs in one camera view)")->required();
  cmd->add_option("--min-hz", o->min_hz, "lowest usable frequency")->required();
  cmd->add_option("--max-hz", o->max_hz, "highest usable frequency")->required();
  cmd->callback([&ctx, o] { ctx.action = [&ctx, o] { return plan(ctx, *o); }; });
}

}  // namespace vlp::admin
