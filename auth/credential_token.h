#pragma once
// The text of a credential, as vlp-admin prints it once and a robot or an
// operator presents it:
//
//   vlp1.<key id>.<secret>
//   vlp1.3f9c0a7d12e4b856.kX2b...43 characters...
//
// The key id (16 lowercase hex digits, random) names the credential's row,
// so the server finds it with one indexed read instead of hashing the
// secret against every row; it is not secret and appears in listings and
// logs. The secret is kSecretBytes random bytes in base64url without
// padding; only its salted hash is stored (credential_hash.h).
//
// Thread safety: pure functions.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace vlp::auth {

inline constexpr std::string_view kTokenPrefix = "vlp1.";
inline constexpr std::size_t kKeyIdBytes = 8;
inline constexpr std::size_t kKeyIdChars = 2 * kKeyIdBytes;
inline constexpr std::size_t kSecretBytes = 32;  // 256 bits: see credential_hash.h
inline constexpr std::size_t kSecretChars = 43;   // base64url of 32 bytes, no padding
inline constexpr std::size_t kTokenChars = kTokenPrefix.size() + kKeyIdChars + 1 + kSecretChars;

struct CredentialToken {
  std::string key_id;  // 16 lowercase hex digits
  std::string secret;  // 43 base64url characters
};

// True for text that starts like a credential (so the server knows to look
// it up rather than compare it with a configured token).
bool looks_like_credential(std::string_view text);

// The token's parts, or nullopt if `text` is not exactly one well-formed
// token (prefix, key id, dot, secret; nothing before or after).
std::optional<CredentialToken> parse_credential(std::string_view text);

std::string format_credential(const CredentialToken& token);

// Helpers shared with credential_hash.cpp.
bool is_lower_hex(std::string_view text);
std::string to_lower_hex(std::string_view bytes);
std::string to_base64url(std::string_view bytes);

}  // namespace vlp::auth
