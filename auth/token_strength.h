#pragma once
// Whether a token written into the server's configuration (the bootstrap
// admin token, the legacy shared robot token) is fit for a real network:
// long enough, and not one of the placeholders the examples in deploy/
// carry ("change-me-admin", "change-me-robots") or anything like them. The
// server refuses to start on a weak one unless told it is a test
// (allow_test_tokens, --allow-test-tokens), and then says so loudly.
//
// Thread safety: pure functions.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace vlp::auth {

// 16 characters of `openssl rand -base64 32` carry ~96 bits; the examples
// in the docs make 32 random bytes (44 characters).
inline constexpr std::size_t kMinConfiguredTokenChars = 16;

// Matched case-insensitively anywhere in the token: the deploy/ example's
// placeholders and the usual ways of writing one.
inline constexpr std::array<std::string_view, 6> kPlaceholderMarkers{
    "change-me", "changeme", "change_me", "placeholder", "replace-me", "example"};

// nullopt if `token` is fit; otherwise why not ("is empty", "is 9
// characters, fewer than 16", "contains the placeholder 'change-me'"),
// without repeating the token itself.
std::optional<std::string> token_weakness(std::string_view token);

}  // namespace vlp::auth
