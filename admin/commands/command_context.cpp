#include "admin/commands/command_context.h"

#include <chrono>
#include <cmath>

#include "admin/exit_codes.h"
#include "proto/result_codes.h"

namespace vlp::admin {

std::string tls_options_problem(const GlobalOptions& global) {
  if (global.plain) {
    if (!global.ca_file.empty() || !global.server_name.empty() || !global.client_certificate.empty() ||
        !global.client_key.empty()) {
      return "--plain goes with none of --ca-file, --server-name, --client-certificate, --client-key";
    }
    return {};
  }
  if (global.ca_file.empty()) {
    return "no CA file to verify the server's certificate with: pass --ca-file (or set VLP_CA_FILE), or --plain "
           "(VLP_PLAIN=1) for a server configured with transport \"plain\"";
  }
  if (global.client_certificate.empty() != global.client_key.empty()) {
    return "--client-certificate and --client-key go together";
  }
  return {};
}

int call_server(CommandContext& ctx, const v1::AdminRequest& request, v1::AdminReply* reply) {
  if (!ctx.send) {
    Expected<Endpoint> endpoint = parse_endpoint(ctx.global.server);
    if (!endpoint.ok()) {
      ctx.err << "vlp-admin: --server: " << endpoint.error().message << "\n";
      return kExitUsage;
    }
    if (const std::string problem = tls_options_problem(ctx.global); !problem.empty()) {
      ctx.err << "vlp-admin: " << problem << "\n";
      return kExitUsage;
    }
    AdminClientOptions options;
    options.endpoint = *endpoint;
    options.token = ctx.global.token;
    options.plaintext = ctx.global.plain;
    options.tls = transport::TlsClientSettings{ctx.global.ca_file, ctx.global.server_name,
                                               ctx.global.client_certificate, ctx.global.client_key};
    options.timeout = std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(ctx.global.timeout_s * 1e3)));
    std::shared_ptr<AdminClient> client = AdminClient::create(std::move(options));
    ctx.send = [client](const v1::AdminRequest& r) { return client->call(r); };
  }
  CallResult result = ctx.send(request);
  if (!result.ok) {
    ctx.err << "vlp-admin: " << to_string(result.error.failure) << ": " << result.error.message << "\n";
    return kExitConnection;
  }
  if (result.reply.result() != v1::RESULT_CODE_OK) {
    ctx.err << "vlp-admin: the server refused: " << proto::to_string(result.reply.result());
    if (!result.reply.message().empty()) ctx.err << ": " << result.reply.message();
    ctx.err << "\n";
    const bool auth = result.reply.result() == v1::RESULT_CODE_PERMISSION_DENIED ||
                      result.reply.result() == v1::RESULT_CODE_AUTHENTICATION_FAILED;
    if (auth && ctx.global.token.empty()) {
      ctx.err << "vlp-admin: no credential given; pass --token or set VLP_ADMIN_TOKEN\n";
    }
    return kExitRefused;
  }
  *reply = std::move(result.reply);
  return kExitOk;
}

}  // namespace vlp::admin
