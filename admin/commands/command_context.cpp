#include "admin/commands/command_context.h"

#include <chrono>
#include <cmath>

#include "admin/exit_codes.h"
#include "proto/result_codes.h"

namespace vlp::admin {

int call_server(CommandContext& ctx, const v1::AdminRequest& request, v1::AdminReply* reply) {
  if (!ctx.send) {
    Expected<Endpoint> endpoint = parse_endpoint(ctx.global.server);
    if (!endpoint.ok()) {
      ctx.err << "vlp-admin: --server: " << endpoint.error().message << "\n";
      return kExitUsage;
    }
    AdminClientOptions options;
    options.endpoint = *endpoint;
    options.token = ctx.global.token;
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
