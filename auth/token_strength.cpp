#include "auth/token_strength.h"

#include <algorithm>
#include <cctype>

namespace vlp::auth {

std::optional<std::string> token_weakness(std::string_view token) {
  if (token.empty()) return std::string("is empty");
  std::string lower(token);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (std::string_view marker : kPlaceholderMarkers) {
    if (lower.find(marker) != std::string::npos) {
      return "contains the placeholder '" + std::string(marker) + "'; make one with: openssl rand -base64 32";
    }
  }
  if (token.size() < kMinConfiguredTokenChars) {
    return "is " + std::to_string(token.size()) + " characters, fewer than " +
           std::to_string(kMinConfiguredTokenChars) + "; make one with: openssl rand -base64 32";
  }
  return std::nullopt;
}

}  // namespace vlp::auth
