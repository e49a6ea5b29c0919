// vlp-admin credentials make | list | revoke: the server's stored
// credentials (docs/admin-cli.md, "credentials"). Only a server-admin
// credential or the bootstrap admin token may run these.
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "admin/commands/command_context.h"
#include "admin/exit_codes.h"
#include "admin/text_table.h"
#include "auth/roles.h"

namespace vlp::admin {
namespace {

struct MakeOptions {
  std::string role;
  std::string building;
  std::string name;
};

std::string describe(const v1::CredentialInfo& c) {
  return "'" + c.name() + "' (" + c.role() + (c.building().empty() ? "" : " of '" + c.building() + "'") +
         ", key id " + c.key_id() + ")";
}

int make(CommandContext& ctx, const MakeOptions& options) {
  // The role and its building scope are checked here first, so a typo is a
  // usage error naming the accepted roles rather than a refusal.
  Expected<auth::Role> role = auth::parse_role(options.role);
  if (!role) {
    ctx.err << "vlp-admin: --role: " << role.error().message << "\n";
    return kExitUsage;
  }
  if (Status s = auth::check_scope(*role, options.building); !s) {
    ctx.err << "vlp-admin: " << s.error().message << " (--building)\n";
    return kExitUsage;
  }
  v1::AdminRequest request;
  v1::CredentialMake* m = request.mutable_credential_make();
  m->set_name(options.name);
  m->set_role(auth::to_string(*role));
  m->set_building(options.building);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  const v1::CredentialMade& made = reply.credential_made();
  // The token alone on stdout, so that `token=$(vlp-admin credentials make ...)` keeps it.
  ctx.out << made.token() << "\n";
  ctx.err << "vlp-admin: made credential " << describe(made.credential())
          << "; its token (on standard output) is shown this once and the server keeps only its hash: store it now\n";
  return kExitOk;
}

int list(CommandContext& ctx) {
  v1::AdminRequest request;
  request.mutable_credential_list();
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  Table table({{"NAME"}, {"ROLE"}, {"BUILDING"}, {"KEY ID"}, {"CREATED (UTC)"}, {"REVOKED (UTC)"}});
  for (const v1::CredentialInfo& c : reply.credential_list().credentials()) {
    table.add_row({c.name(), c.role(), c.building().empty() ? "*" : c.building(), c.key_id(),
                   format_utc(c.created_unix_ns()), format_utc(c.revoked_unix_ns())});
  }
  if (table.rows() == 0) {
    ctx.err << "vlp-admin: the server has no credentials; make one with `vlp-admin credentials make`\n";
    return kExitOk;
  }
  table.print(ctx.out);
  return kExitOk;
}

int revoke(CommandContext& ctx, const std::string& name) {
  v1::AdminRequest request;
  request.mutable_credential_revoke()->set_name(name);
  v1::AdminReply reply;
  if (int code = call_server(ctx, request, &reply); code != kExitOk) return code;
  ctx.out << "revoked credential " << describe(reply.credential()) << " at "
          << format_utc(reply.credential().revoked_unix_ns()) << "; its live sessions end\n";
  return kExitOk;
}

}  // namespace

void register_credential_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* credentials =
      app.add_subcommand("credentials", "make, list and revoke the server's robot and admin credentials");
  credentials->require_subcommand(1);

  auto options = std::make_shared<MakeOptions>();
  CLI::App* mk = credentials->add_subcommand("make", "make a credential; prints its token once");
  mk->add_option("--role", options->role, "robot, surveyor, read-only, map-writer or server-admin")->required();
  mk->add_option("--building", options->building,
                 "the building it is limited to (robot, surveyor: required; read-only, map-writer: optional)");
  mk->add_option("--name", options->name, "a unique name: letters, digits, '.', '_', '-' (at most 64)")->required();
  mk->callback([&ctx, options] { ctx.action = [&ctx, options] { return make(ctx, *options); }; });

  CLI::App* ls = credentials->add_subcommand("list", "list credentials (never their secrets), revoked ones too");
  ls->callback([&ctx] { ctx.action = [&ctx] { return list(ctx); }; });

  auto name = std::make_shared<std::string>();
  CLI::App* rv = credentials->add_subcommand("revoke", "revoke a credential; its live sessions end");
  rv->add_option("NAME", *name, "the credential's name")->required();
  rv->callback([&ctx, name] { ctx.action = [&ctx, name] { return revoke(ctx, *name); }; });
}

}  // namespace vlp::admin
