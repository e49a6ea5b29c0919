// vlp-admin sessions | stats: what the server is doing right now.
#include <string>

#include <CLI/CLI.hpp>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "admin/text_table.h"

namespace vlp::admin {
namespace {

std::string sync_name(v1::SyncPolicy policy) {
  switch (policy) {
    case v1::SYNC_POLICY_FILTER: return "filter";
    case v1::SYNC_POLICY_LATEST: return "latest";
    case v1::SYNC_POLICY_INTERPOLATE: return "interpolate";
    case v1::SYNC_POLICY_UNSPECIFIED: return "default";
    default: return std::to_string(static_cast<int>(policy));
  }
}

std::string mode_name(v1::SessionMode mode) {
  switch (mode) {
    case v1::SESSION_MODE_SURVEY: return "survey";
    case v1::SESSION_MODE_POSITIONING:
    case v1::SESSION_MODE_UNSPECIFIED: return "positioning";
    default: return std::to_string(static_cast<int>(mode));
  }
}

int sessions(CommandContext& ctx) {
  v1::AdminRequest request;
  request.mutable_sessions();
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  using A = Table::Align;
  Table table({{"SESSION"},
               {"ROBOT"},
               {"BUILDING"},
               {"CREDENTIAL"},
               {"PEER"},
               {"CONNECTED (UTC)"},
               {"FRAMES", A::kRight},
               {"POSITIONS", A::kRight},
               {"DROPPED", A::kRight},
               {"MAP", A::kRight},
               {"SYNC"},
               {"MODE"},
               {"MOUNT ROLL/PITCH (deg)", A::kRight},
               {"DISC SCALE %", A::kRight},
               {"YAW BIAS (deg)", A::kRight}});
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  for (const v1::SessionInfo& s : reply.sessions().sessions()) {
    const bool learnt = s.calibration_fixes() > 0;
    table.add_row({s.session_id(), s.robot_id(), s.building(), s.credential().empty() ? "(shared token)" : s.credential(),
                   s.peer(), format_utc(s.connected_unix_ns()),
                   std::to_string(s.frames_received()), std::to_string(s.positions_sent()),
                   std::to_string(s.frames_dropped()), std::to_string(s.map_version()), sync_name(s.sync_policy()),
                   mode_name(s.mode()),
                   learnt ? format_fixed(s.mount_roll_rad() * kDeg, 3) + " / " +
                                format_fixed(s.mount_pitch_rad() * kDeg, 3)
                          : "-",
                   learnt ? format_fixed(s.disc_scale() * 100.0, 2) : "-",
                   s.has_yaw_bias_rad() ? format_fixed(s.yaw_bias_rad() * kDeg, 3) : "-"});
  }
  if (table.rows() == 0) {
    ctx.err << "vlp-admin: no robot sessions\n";
    return kExitOk;
  }
  table.print(ctx.out);
  return kExitOk;
}

int stats(CommandContext& ctx) {
  v1::AdminRequest request;
  request.mutable_stats();
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  const v1::Stats& s = reply.stats();
  using A = Table::Align;
  Table table({{"METRIC"}, {"VALUE", A::kRight}});
  table.add_row({"uptime", format_duration(s.uptime_ns())});
  table.add_row({"connections open", std::to_string(s.connections_open())});
  table.add_row({"connections total", std::to_string(s.connections_total())});
  table.add_row({"frames received", std::to_string(s.frames_received())});
  table.add_row({"positions sent", std::to_string(s.positions_sent())});
  table.add_row({"no-fixes sent", std::to_string(s.no_fixes_sent())});
  table.add_row({"frames dropped", std::to_string(s.frames_dropped())});
  table.add_row({"protocol errors", std::to_string(s.protocol_errors())});
  table.add_row({"latency p50 (ms)", format_fixed(s.latency_p50_ms(), 2)});
  table.add_row({"latency p99 (ms)", format_fixed(s.latency_p99_ms(), 2)});
  table.print(ctx.out);
  return kExitOk;
}

}  // namespace

void register_session_commands(CLI::App& app, CommandContext& ctx) {
  app.add_subcommand("sessions", "list live robot sessions")->callback([&ctx] {
    ctx.action = [&ctx] { return sessions(ctx); };
  });
  app.add_subcommand("stats", "server counters and frame-to-position latency")->callback([&ctx] {
    ctx.action = [&ctx] { return stats(ctx); };
  });
}

}  // namespace vlp::admin
