#pragma once
// What every vlp-admin subcommand shares: the global options, where to
// print, and the one action the parsed command line chose. Each subcommand
// lives in its own file and registers itself on the CLI11 app from
// admin/cli.cpp; its callback stores the action, which runs after parsing
// and returns an exit code (admin/exit_codes.h).
//
// Thread safety: none; vlp-admin is single-threaded.

#include <functional>
#include <ostream>
#include <string>

#include "admin/admin_client.h"
#include "admin/endpoint.h"
#include "vlp/v1/admin.pb.h"

namespace CLI {
class App;
}

namespace vlp::admin {

inline constexpr double kDefaultTimeoutS = 5.0;
inline constexpr double kMaxTimeoutS = 3600.0;

struct GlobalOptions {
  std::string server{kDefaultServer};  // --server or VLP_SERVER
  std::string token;                   // --token or VLP_ADMIN_TOKEN: a credential or the bootstrap token
  double timeout_s = kDefaultTimeoutS;  // --timeout-s
};

struct CommandContext {
  CommandContext(std::ostream& out_stream, std::ostream& err_stream) : out(out_stream), err(err_stream) {}

  GlobalOptions global;
  std::ostream& out;  // results (tables, JSON)
  std::ostream& err;  // diagnostics, prefixed "vlp-admin: "
  std::function<int()> action;
  // Replaceable so unit tests can answer without a server; by default an
  // AdminClient built from `global`.
  std::function<CallResult(const v1::AdminRequest&)> send;
};

// Sends `request` and, if the server answered OK, stores the reply and
// returns kExitOk; otherwise prints why to ctx.err and returns kExitUsage
// (bad --server), kExitConnection or kExitRefused.
int call_server(CommandContext& ctx, const v1::AdminRequest& request, v1::AdminReply* reply);

// Registration, one per file in admin/commands/.
void register_map_commands(CLI::App& app, CommandContext& ctx);      // map upload/download/list/delete
void register_session_commands(CLI::App& app, CommandContext& ctx);  // sessions, stats
void register_plan_command(CLI::App& app, CommandContext& ctx);      // plan-frequencies
void register_calibrate_command(CLI::App& app, CommandContext& ctx); // calibrate (calibrate_command.cpp)
void register_survey_commands(CLI::App& app, CommandContext& ctx);   // survey status/finish
void register_credential_commands(CLI::App& app, CommandContext& ctx);  // credentials make/list/revoke

}  // namespace vlp::admin
