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
  // How the connection is secured: TLS 1.3, the server's certificate
  // verified against ca_file and server_name (empty: --server's host),
  // unless plain (a server with transport "plain").
  std::string ca_file;             // --ca-file or VLP_CA_FILE
  std::string server_name;         // --server-name or VLP_SERVER_NAME
  std::string client_certificate;  // --client-certificate or VLP_CLIENT_CERTIFICATE
  std::string client_key;          // --client-key or VLP_CLIENT_KEY
  bool plain = false;              // --plain or VLP_PLAIN=1
};

// The global TLS options checked together; empty if they can be used,
// else what is wrong (the caller exits with kExitUsage).
std::string tls_options_problem(const GlobalOptions& global);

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
