#pragma once
// Who may read the HTTP API: the ONE function that decides it.
//
// Today a read needs the admin token (server_config.h), presented as
//   Authorization: Bearer <token>
// When per-building read-only credentials exist, this function's body is
// what changes (it is given the building a request reads, or "" for reads
// across buildings); its callers and their answers stay as they are.
//
// Thread safety: pure functions.

#include <string_view>

#include "server/server_config.h"

namespace vlp::server {

enum class ReadAccess {
  kGranted,
  kMissing,    // no Authorization header: 401, not counted as a guess
  kMalformed,  // not "Bearer <token>": 401, not counted as a guess
  kDenied,     // a Bearer token that is not valid: 401, throttled like a wrong admin token
};

ReadAccess check_read_credential(std::string_view authorization, std::string_view building,
                                 const ServerConfig& config);

// "Bearer abc" -> "abc" (the scheme case-insensitive, RFC 6750); empty if
// the header is not a Bearer credential.
std::string_view bearer_token(std::string_view authorization);

}  // namespace vlp::server
