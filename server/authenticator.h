#pragma once
// Who a client is, from the credentials it presents: Hello.credentials for
// a robot session, AdminRequest.credentials for each admin request. The
// session and the admin handler ask this where they compared tokens
// before; what an admin request may then do is admin_permissions.h's.
//
// Refusals (Refusal.fatal is set for Hello's sake; the admin handler sends
// the code and message in its AdminReply):
//   AUTHENTICATION_FAILED  not a credential of this server: unknown, wrong
//                          secret, malformed, revoked (named once the
//                          secret matched), or none given
//   PERMISSION_DENIED      a valid credential whose role or building does
//                          not allow what it was presented for
//   INTERNAL               the credential store cannot be read
//
// Thread safety: implementations are safe from any thread. Calls may block
// on the store: call them on the worker pool.

#include <string>
#include <string_view>
#include <variant>

#include "auth/roles.h"
#include "server/client_message.h"
#include "vlp/v1/common.pb.h"

namespace vlp::server {

struct Principal {
  enum class Kind {
    kCredential,           // a stored credential: grant, name and key_id are set
    kBootstrapAdminToken,  // config admin_token: may only make, list and revoke credentials
    kSharedRobotToken,     // config robot_token (legacy): any building, any session mode
  };
  Kind kind = Kind::kCredential;
  auth::Grant grant;
  std::string name;    // the credential's name, or what the token is ("bootstrap admin token")
  std::string key_id;  // kCredential only
};

using Authentication = std::variant<Principal, Refusal>;

class Authenticator {
 public:
  virtual ~Authenticator() = default;
  // A Hello: may these credentials open a session of `mode` in `building`?
  virtual Authentication admit_robot(std::string_view credentials, std::string_view building,
                                     v1::SessionMode mode) = 0;
  // An AdminRequest: whose is it?
  virtual Authentication identify_admin(std::string_view credentials) = 0;
};

}  // namespace vlp::server
