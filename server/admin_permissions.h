#pragma once
// What an AdminRequest asks for (auth::Action and the building it names)
// and whether its sender may (auth/roles.h): the bootstrap admin token only
// manages credentials, the shared robot token administers nothing, a
// stored credential as its role and building allow. Listings (maps,
// sessions) name no building; the handler filters them by the sender's.
//
// Thread safety: pure functions.

#include <optional>
#include <string>

#include "auth/roles.h"
#include "server/authenticator.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

struct AdminAsk {
  auth::Action action = auth::Action::kReadStats;
  std::string building;  // empty: server-wide, or a listing
};

// nullopt for a request that names no request (REQUEST_NOT_SET).
std::optional<AdminAsk> what_it_asks(const v1::AdminRequest& request);

// nullopt if `who` may send `request`; otherwise a PERMISSION_DENIED
// refusal that names the sender, the role and what was asked.
std::optional<Refusal> check_admin_permission(const Principal& who, const v1::AdminRequest& request);

// The building a listing is limited to for `who` (empty: all).
std::string listing_scope(const Principal& who);

}  // namespace vlp::server
