#include "server/credential_authenticator.h"

#include <spdlog/spdlog.h>

#include "auth/credential_hash.h"
#include "auth/credential_token.h"

namespace vlp::server {
namespace {

Refusal refuse(v1::ResultCode code, std::string message) { return Refusal{code, std::move(message), 0, true}; }

Refusal not_accepted(std::string_view credentials) {
  if (credentials.empty()) {
    return refuse(v1::RESULT_CODE_AUTHENTICATION_FAILED,
                  "no credentials given; make one with `vlp-admin credentials make` (docs/admin-cli.md)");
  }
  return refuse(v1::RESULT_CODE_AUTHENTICATION_FAILED, "the credentials are not a credential of this server");
}

}  // namespace

CredentialAuthenticator::CredentialAuthenticator(std::string bootstrap_admin_token, std::string shared_robot_token,
                                                 std::shared_ptr<CredentialSource> source)
    : bootstrap_admin_token_(std::move(bootstrap_admin_token)),
      shared_robot_token_(std::move(shared_robot_token)),
      source_(std::move(source)) {}

Authentication CredentialAuthenticator::identify(std::string_view credentials) {
  if (auth::looks_like_credential(credentials)) {
    const std::optional<auth::CredentialToken> token = auth::parse_credential(credentials);
    if (!token) {
      return refuse(v1::RESULT_CODE_AUTHENTICATION_FAILED,
                    "the credentials start like a vlp1 credential but are not one (vlp1.<16 hex digits>.<" +
                        std::to_string(auth::kSecretChars) + " base64url characters>): copied in part?");
    }
    if (!source_) return not_accepted(credentials);
    Expected<std::optional<storage::CredentialRow>> found = source_->find(token->key_id);
    if (!found) {
      // A damaged row or an unreadable store: the details are for the log,
      // not for a client that has not proved anything yet.
      spdlog::error("credential {}: {}", token->key_id, found.error().message);
      if (found.error().code == ErrorCode::kInvalidArgument) return not_accepted(credentials);
      return refuse(v1::RESULT_CODE_INTERNAL, "the credential store cannot be read; see the server's log");
    }
    // Unknown key id and wrong secret read the same, so that guessing
    // tells nothing about which key ids exist.
    if (!*found) return not_accepted(credentials);
    const storage::CredentialRow& row = **found;
    Expected<auth::Role> role = auth::parse_role(row.role);  // the store checked it; kept defensive
    if (!role) return not_accepted(credentials);
    const auth::HashedFields fields{row.key_id, *role, row.building};
    if (!auth::verify_credential(fields, row.salt_hex, row.hash_hex, token->secret)) return not_accepted(credentials);
    if (row.revoked_unix_ns != 0) {
      return refuse(v1::RESULT_CODE_AUTHENTICATION_FAILED, "credential '" + row.name + "' has been revoked");
    }
    return Principal{Principal::Kind::kCredential, auth::Grant{*role, row.building}, row.name, row.key_id};
  }
  if (!bootstrap_admin_token_.empty() && auth::constant_time_equal(credentials, bootstrap_admin_token_)) {
    return Principal{Principal::Kind::kBootstrapAdminToken, {}, "bootstrap admin token", ""};
  }
  if (!shared_robot_token_.empty() && auth::constant_time_equal(credentials, shared_robot_token_)) {
    return Principal{Principal::Kind::kSharedRobotToken, {}, "shared robot token", ""};
  }
  return not_accepted(credentials);
}

Authentication CredentialAuthenticator::admit_robot(std::string_view credentials, std::string_view building,
                                                    v1::SessionMode mode) {
  Authentication who = identify(credentials);
  auto* principal = std::get_if<Principal>(&who);
  if (!principal) return who;
  switch (principal->kind) {
    case Principal::Kind::kSharedRobotToken: return who;  // legacy: any building, any mode (warned at start)
    case Principal::Kind::kBootstrapAdminToken:
      return refuse(v1::RESULT_CODE_PERMISSION_DENIED,
                    "the bootstrap admin token opens no robot session; make a robot credential for building '" +
                        std::string(building) + "'");
    case Principal::Kind::kCredential: break;
  }
  const auth::Action action =
      mode == v1::SESSION_MODE_SURVEY ? auth::Action::kSurveySession : auth::Action::kPositioningSession;
  if (std::optional<std::string> why = auth::denial(principal->grant, action, building)) {
    return refuse(v1::RESULT_CODE_PERMISSION_DENIED, "credential '" + principal->name + "': " + *why);
  }
  return who;
}

Authentication CredentialAuthenticator::identify_admin(std::string_view credentials) {
  Authentication who = identify(credentials);
  auto* principal = std::get_if<Principal>(&who);
  if (principal && principal->kind == Principal::Kind::kSharedRobotToken) {
    return refuse(v1::RESULT_CODE_PERMISSION_DENIED, "the shared robot token cannot send admin requests");
  }
  return who;
}

}  // namespace vlp::server
