#include "server/admin_session_handler.h"

#include <spdlog/spdlog.h>

#include "server/admin_handler.h"
#include "server/run_on_pool.h"
#include "server/wire_replies.h"

namespace vlp::server {

boost::asio::awaitable<void> AdminSessionHandler::on_message(ClientMessage& message, Clock::time_point /*received*/) {
  const v1::AdminRequest& request = std::get<v1::AdminRequest>(message);
  const auto handle_request = [this, &request] { return handle_admin_request(request, context_); };
  // On the admin pool: an upload or a survey solve never holds a positioning worker.
  v1::AdminReply reply = co_await run_on(context_.admin_workers, handle_request);
  if (reply.result() != v1::RESULT_CODE_OK) {
    spdlog::info("{} admin request {} refused ({}): {}", link_.tag(), request.request_id(),
                 v1::ResultCode_Name(reply.result()), reply.message());
  }
  // Each request carries its own credential: a wrong one on an admin
  // connection is slowed and counted like one before it.
  if (reply.result() == v1::RESULT_CODE_AUTHENTICATION_FAILED && !link_.ending()) {
    const bool last = co_await link_.credential_failed("AdminRequest");
    if (link_.ending()) co_return;
    if (last) {
      reply.set_message(reply.message() + "; too many wrong credentials on this connection, closing");
      link_.close_after(encode_reply(proto::MessageType::kAdminReply, reply));
      co_return;
    }
  }
  link_.enqueue(encode_reply(proto::MessageType::kAdminReply, reply));
}

}  // namespace vlp::server
