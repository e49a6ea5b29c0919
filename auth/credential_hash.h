#pragma once
// New credentials and their stored hashes.
//
// The store keeps SHA-256(domain, salt, key id, role, building, secret),
// never the secret. One round of a fast hash is enough here, unlike for
// passwords: the secret is 256 random bits made by the server (RAND_bytes),
// not something a person chose, so there is no dictionary to try and 2^256
// guesses stay out of reach however fast each hash is; a slow KDF (bcrypt,
// Argon2) would only cost the server time at every Hello. The random
// per-row salt keeps equal secrets (there are none, but a broken random
// source could make some) from having equal hashes and rules out tables
// computed ahead for this store. Hashing the key id, role and building
// with the secret binds the row's meaning to it: a row edited in the
// database (a robot credential turned into a server-admin one, or moved to
// another building) no longer verifies. Hashes are compared in constant
// time (CRYPTO_memcmp).
//
// Thread safety: pure functions apart from the random source, which OpenSSL
// makes thread-safe.

#include <cstddef>
#include <string>
#include <string_view>

#include "auth/credential_token.h"
#include "auth/roles.h"
#include "core/expected.h"

namespace vlp::auth {

inline constexpr std::size_t kSaltBytes = 16;
inline constexpr std::size_t kSaltChars = 2 * kSaltBytes;  // stored as lowercase hex
inline constexpr std::size_t kHashChars = 64;              // SHA-256, lowercase hex

// What the hash covers besides the secret.
struct HashedFields {
  std::string key_id;
  Role role = Role::kRobot;
  std::string building;
};

// A freshly made credential: the token to show once and what to store.
struct NewCredential {
  CredentialToken token;
  std::string salt_hex;
  std::string hash_hex;
};

// `count` bytes from OpenSSL's CSPRNG; kInternal if it fails (it then has
// no entropy, and no credential must be made from it).
Expected<std::string> random_bytes(std::size_t count);

// A random key id and secret, a random salt, and the hash over `fields`
// (whose key_id is replaced by the new one).
Expected<NewCredential> make_credential(Role role, std::string_view building);

// Lowercase hex SHA-256 over the fields, the salt (hex as stored) and the secret.
std::string credential_hash(const HashedFields& fields, std::string_view salt_hex, std::string_view secret);

// Whether `secret` hashes to `stored_hash_hex` with `fields` and the salt;
// the comparison takes the same time wherever the hashes differ.
bool verify_credential(const HashedFields& fields, std::string_view salt_hex, std::string_view stored_hash_hex,
                       std::string_view secret);

// Compares secrets in time independent of where they differ (for the
// configured tokens, which are compared as they are).
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace vlp::auth
