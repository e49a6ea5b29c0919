#include "auth/credential_token.h"

#include <algorithm>
#include <array>

namespace vlp::auth {
namespace {

constexpr std::string_view kBase64Url = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

bool is_base64url(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return kBase64Url.find(c) != std::string_view::npos; });
}

}  // namespace

bool is_lower_hex(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

std::string to_lower_hex(std::string_view bytes) {
  constexpr std::string_view kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes.size());
  for (unsigned char b : bytes) {
    out.push_back(kDigits[b >> 4]);
    out.push_back(kDigits[b & 0x0f]);
  }
  return out;
}

std::string to_base64url(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() * 4 + 2) / 3);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out.push_back(kBase64Url[(v >> 18) & 63]);
    out.push_back(kBase64Url[(v >> 12) & 63]);
    out.push_back(kBase64Url[(v >> 6) & 63]);
    out.push_back(kBase64Url[v & 63]);
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out.push_back(kBase64Url[(v >> 18) & 63]);
    out.push_back(kBase64Url[(v >> 12) & 63]);
    if (rest == 2) out.push_back(kBase64Url[(v >> 6) & 63]);
  }
  return out;
}

bool looks_like_credential(std::string_view text) { return text.starts_with(kTokenPrefix); }

std::optional<CredentialToken> parse_credential(std::string_view text) {
  if (text.size() != kTokenChars || !text.starts_with(kTokenPrefix)) return std::nullopt;
  const std::string_view key_id = text.substr(kTokenPrefix.size(), kKeyIdChars);
  if (text[kTokenPrefix.size() + kKeyIdChars] != '.') return std::nullopt;
  const std::string_view secret = text.substr(kTokenPrefix.size() + kKeyIdChars + 1);
  if (!is_lower_hex(key_id) || secret.size() != kSecretChars || !is_base64url(secret)) return std::nullopt;
  return CredentialToken{std::string(key_id), std::string(secret)};
}

std::string format_credential(const CredentialToken& token) {
  return std::string(kTokenPrefix) + token.key_id + "." + token.secret;
}

}  // namespace vlp::auth
