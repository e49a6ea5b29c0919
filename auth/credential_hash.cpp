#include "auth/credential_hash.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

namespace vlp::auth {
namespace {

// Separates this use of SHA-256 from any other and names the scheme, so a
// later scheme can change the layout without ambiguity.
constexpr std::string_view kDomain = "vlp credential v1";

// Each field with its length in front: "ab" + "c" never hashes like "a" + "bc".
void append_field(std::string& out, std::string_view field) {
  const auto n = static_cast<std::uint32_t>(field.size());
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((n >> shift) & 0xff));
  out.append(field);
}

}  // namespace

Expected<std::string> random_bytes(std::size_t count) {
  std::string out(count, '\0');
  if (count > 0 && RAND_bytes(reinterpret_cast<unsigned char*>(out.data()), static_cast<int>(count)) != 1) {
    return make_error(ErrorCode::kInternal, "the random source (OpenSSL RAND_bytes) failed");
  }
  return out;
}

std::string credential_hash(const HashedFields& fields, std::string_view salt_hex, std::string_view secret) {
  std::string input;
  input.reserve(kDomain.size() + salt_hex.size() + fields.key_id.size() + fields.building.size() + secret.size() + 48);
  append_field(input, kDomain);
  append_field(input, salt_hex);
  append_field(input, fields.key_id);
  append_field(input, to_string(fields.role));
  append_field(input, fields.building);
  append_field(input, secret);
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(input.data(), input.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1) {
    OPENSSL_cleanse(input.data(), input.size());
    return std::string();  // verifies against nothing
  }
  OPENSSL_cleanse(input.data(), input.size());  // it held the secret
  return to_lower_hex(std::string_view(reinterpret_cast<const char*>(digest.data()), length));
}

Expected<NewCredential> make_credential(Role role, std::string_view building) {
  Expected<std::string> key = random_bytes(kKeyIdBytes);
  if (!key) return key.error();
  Expected<std::string> secret = random_bytes(kSecretBytes);
  if (!secret) return secret.error();
  Expected<std::string> salt = random_bytes(kSaltBytes);
  if (!salt) return salt.error();
  NewCredential made;
  made.token.key_id = to_lower_hex(*key);
  made.token.secret = to_base64url(*secret);
  OPENSSL_cleanse(secret->data(), secret->size());
  made.salt_hex = to_lower_hex(*salt);
  made.hash_hex = credential_hash(HashedFields{made.token.key_id, role, std::string(building)}, made.salt_hex,
                                  made.token.secret);
  if (made.hash_hex.size() != kHashChars) return make_error(ErrorCode::kInternal, "SHA-256 (OpenSSL) failed");
  return made;
}

bool verify_credential(const HashedFields& fields, std::string_view salt_hex, std::string_view stored_hash_hex,
                       std::string_view secret) {
  const std::string computed = credential_hash(fields, salt_hex, secret);
  if (computed.size() != kHashChars || stored_hash_hex.size() != kHashChars) return false;
  return CRYPTO_memcmp(computed.data(), stored_hash_hex.data(), kHashChars) == 0;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  // The length is not secret (it is in the config's documentation); the
  // bytes are, so every byte of the longer one is looked at.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

}  // namespace vlp::auth
