#pragma once
// Admin requests (map put / get / list / delete, sessions, stats, survey
// status / finish / discard, credentials make / list / revoke) against the
// store and the server's state. Each request's credentials are checked
// first (authenticator.h), then whether their role and building allow it
// (admin_permissions.h). Runs on the worker pool: the store does
// disk I/O that must not stall the I/O thread.
//
// Thread safety: safe to call concurrently (the registry serialises store
// access).

#include "server/server_context.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

v1::AdminReply handle_admin_request(const v1::AdminRequest& request, ServerContext& context);

// The one way a map becomes a building's next version: the store validates
// it and writes it in one transaction, then the building's sessions get it
// at their next frame. Used by MapPut and by SurveyFinish with upload.
Expected<MapVersionInfo> store_and_publish(LedMap map, ServerContext& context);
void fill_map_summary(const MapVersionInfo& info, v1::MapSummary* out);

}  // namespace vlp::server
