#pragma once
// Who may read the HTTP API: the ONE function that decides it.
//
// A read presents a credential of the server's store as
//   Authorization: Bearer vlp1.<key id>.<secret>
// and is decided as the same read over the robot port would be
// (auth/roles.h): a read-only, map-writer or server-admin credential, scoped
// to the building read or to every building. Listings (buildings, sessions)
// are allowed to a building-scoped credential and shown filtered to its
// building (`scope`). The bootstrap admin token, robot and surveyor
// credentials and the legacy shared robot token read nothing: they are
// refused as forbidden (403), not throttled, since they prove who the
// client is.
//
// Thread safety: as the Authenticator given (CredentialAuthenticator is
// safe from any thread).

#include <string>
#include <string_view>

#include "auth/roles.h"
#include "server/authenticator.h"

namespace vlp::server {

enum class ReadAccess {
  kGranted,
  kMissing,    // no Authorization header: 401, not counted as a guess
  kMalformed,  // not "Bearer <token>": 401, not counted as a guess
  kDenied,     // a Bearer token that is no credential of this server: 401, throttled
  kForbidden,  // a valid credential whose role or building does not allow the read: 403
  kUnavailable,  // the credential store cannot be read: 503
};

struct ReadDecision {
  ReadAccess access = ReadAccess::kMissing;
  // kGranted: the building the credential is limited to ("" = every
  // building); listings show only it.
  std::string scope;
  // Not granted: why, for the client.
  std::string message;
};

// `action` is kReadMaps or kReadSessions; `building` the one the request
// reads, "" for a listing across buildings.
ReadDecision check_read_credential(std::string_view authorization, auth::Action action, std::string_view building,
                                   Authenticator& authenticator);

// "Bearer abc" -> "abc" (the scheme case-insensitive, RFC 6750); empty if
// the header is not a Bearer credential.
std::string_view bearer_token(std::string_view authorization);

}  // namespace vlp::server
