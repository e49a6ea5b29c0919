#include "server/http_auth.h"

#include <cctype>

#include "server/handshake.h"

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

ReadAccess check_read_credential(std::string_view authorization, std::string_view building,
                                 const ServerConfig& config) {
  (void)building;  // every building, until per-building credentials
  if (authorization.empty()) return ReadAccess::kMissing;
  const std::string_view token = bearer_token(authorization);
  if (token.empty()) return ReadAccess::kMalformed;
  return tokens_equal(token, config.admin_token) ? ReadAccess::kGranted : ReadAccess::kDenied;
}

}  // namespace vlp::server
