#pragma once
// Admin requests (map put / get / list / delete, sessions, stats) against the
// map store and the server's state. Runs on the worker pool: the store does
// disk I/O that must not stall the I/O thread.
//
// Thread safety: safe to call concurrently (the registry serialises store
// access).

#include "server/server_context.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

v1::AdminReply handle_admin_request(const v1::AdminRequest& request, ServerContext& context);

}  // namespace vlp::server
