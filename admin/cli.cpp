#include "admin/cli.h"

#include <CLI/CLI.hpp>

#include "admin/commands/replay_command.h"
#include "admin/exit_codes.h"

namespace vlp::admin {

int run_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err,
            std::function<CallResult(const v1::AdminRequest&)> send) {
  CommandContext ctx(out, err);
  ctx.send = std::move(send);

  CLI::App app{"vlp-admin: manage a vlp-server's building maps and look at its sessions"};
  app.set_version_flag("--version", "vlp-admin 0.1.0 (wire protocol v1)");
  app.add_option("-s,--server", ctx.global.server, "server as HOST:PORT")
      ->envname("VLP_SERVER")
      ->capture_default_str();
  app.add_option("-t,--token", ctx.global.token, "an admin credential (vlp1....) or the server's bootstrap admin token")->envname("VLP_ADMIN_TOKEN");
  app.add_option("--ca-file", ctx.global.ca_file, "PEM: the CA the server's TLS certificate must chain to")
      ->envname("VLP_CA_FILE");
  app.add_option("--server-name", ctx.global.server_name,
                 "the name the server's certificate must carry (default: --server's host)")
      ->envname("VLP_SERVER_NAME");
  app.add_option("--client-certificate", ctx.global.client_certificate,
                 "PEM: a client certificate, for a server that asks for one (with --client-key)")
      ->envname("VLP_CLIENT_CERTIFICATE");
  app.add_option("--client-key", ctx.global.client_key, "PEM: the client certificate's key")->envname("VLP_CLIENT_KEY");
  app.add_flag("--plain", ctx.global.plain, "plain TCP, no TLS: only for a server configured with transport plain")
      ->envname("VLP_PLAIN");
  app.add_option("--timeout-s", ctx.global.timeout_s, "give up on the server after this many seconds")
      ->check(CLI::Range(0.001, kMaxTimeoutS))
      ->capture_default_str();
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 ok, 2 usage, 3 connection failed or timed out, 4 server refused, 5 bad input or output file.\n"
      "See docs/admin-cli.md.\n");

  register_map_commands(app, ctx);
  register_session_commands(app, ctx);
  register_plan_command(app, ctx);
  register_calibrate_command(app, ctx);
  register_replay_command(app, ctx);
  register_survey_commands(app, ctx);
  register_credential_commands(app, ctx);
  // Further subcommands are added here, each from its own file in
  // admin/commands/.

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);  // prints help, version or the error
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (!ctx.action) {
    err << "vlp-admin: no command given\n";
    return kExitUsage;
  }
  return ctx.action();
}

}  // namespace vlp::admin
