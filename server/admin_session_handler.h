#pragma once
// An admin connection's business (session_handler.h): each AdminRequest
// answered on the admin pool (admin_handler.h), with its own credential; a
// wrong one is slowed and counted like one before the handshake.
//
// Thread safety: as SessionHandler.

#include <functional>

#include "server/server_context.h"
#include "server/session_handler.h"

namespace vlp::server {

class AdminSessionHandler final : public SessionHandler {
 public:
  AdminSessionHandler(ServerContext& context, SessionLink& link) : context_(context), link_(link) {}

  boost::asio::awaitable<void> on_message(ClientMessage& message, Clock::time_point received) override;
  bool finish(std::function<void()> /*done*/) override { return false; }  // no pipeline
  std::uint64_t unanswered_frames() const override { return 0; }
  void on_closed(PipelineHold /*hold*/) override {}
  bool describe(v1::SessionInfo& /*out*/) const override { return false; }  // lists robots only

 private:
  ServerContext& context_;
  SessionLink& link_;
};

}  // namespace vlp::server
