#pragma once
// The server's Authenticator: stored credentials (vlp1.<key id>.<secret>,
// looked up by key id and checked against their salted hash), the bootstrap
// admin token (config admin_token), and the legacy shared robot token
// (config robot_token, only if configured). Configured tokens are compared
// in constant time; a stored credential's hash too (auth/credential_hash.h).
//
// Thread safety: immutable after construction; the source is thread-safe.

#include <memory>
#include <string>

#include "server/authenticator.h"
#include "server/credential_source.h"

namespace vlp::server {

class CredentialAuthenticator final : public Authenticator {
 public:
  // Empty tokens are off. `source` may be null: no stored credentials.
  CredentialAuthenticator(std::string bootstrap_admin_token, std::string shared_robot_token,
                          std::shared_ptr<CredentialSource> source);

  Authentication admit_robot(std::string_view credentials, std::string_view building,
                             v1::SessionMode mode) override;
  Authentication identify_admin(std::string_view credentials) override;

 private:
  Authentication identify(std::string_view credentials);

  const std::string bootstrap_admin_token_;
  const std::string shared_robot_token_;
  const std::shared_ptr<CredentialSource> source_;
};

}  // namespace vlp::server
