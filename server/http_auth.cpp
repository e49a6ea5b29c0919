#include "server/http_auth.h"

#include <cctype>
#include <variant>

namespace vlp::server {

std::string_view bearer_token(std::string_view authorization) {
  constexpr std::string_view kScheme = "bearer";
  if (authorization.size() <= kScheme.size() + 1) return {};
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != kScheme[i]) return {};
  }
  if (authorization[kScheme.size()] != ' ') return {};
  std::string_view token = authorization.substr(kScheme.size() + 1);
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  return token;
}

ReadDecision check_read_credential(std::string_view authorization, auth::Action action, std::string_view building,
                                   Authenticator& authenticator) {
  if (authorization.empty()) {
    return {ReadAccess::kMissing, "", "this endpoint needs 'Authorization: Bearer <credential>'"};
  }
  const std::string_view token = bearer_token(authorization);
  if (token.empty()) return {ReadAccess::kMalformed, "", "the Authorization header must be 'Bearer <credential>'"};
  Authentication who = authenticator.identify_admin(token);
  if (const auto* refusal = std::get_if<Refusal>(&who)) {
    switch (refusal->code) {
      case v1::RESULT_CODE_AUTHENTICATION_FAILED: return {ReadAccess::kDenied, "", refusal->message};
      case v1::RESULT_CODE_PERMISSION_DENIED: return {ReadAccess::kForbidden, "", refusal->message};
      default: return {ReadAccess::kUnavailable, "", refusal->message};
    }
  }
  const Principal& principal = std::get<Principal>(who);
  if (principal.kind != Principal::Kind::kCredential) {
    return {ReadAccess::kForbidden, "",
            "the " + principal.name + " reads nothing; make a read-only credential (vlp-admin credentials make "
                                      "--role read-only)"};
  }
  if (std::optional<std::string> why = auth::denial(principal.grant, action, building)) {
    return {ReadAccess::kForbidden, "", "credential '" + principal.name + "': " + *why};
  }
  return {ReadAccess::kGranted, principal.grant.building, ""};
}

}  // namespace vlp::server
