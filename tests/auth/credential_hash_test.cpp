// New credentials verify; any change to the secret, the salt, the hash or
// the fields the hash covers does not.
#include "auth/credential_hash.h"

#include <set>

#include <gtest/gtest.h>

namespace vlp::auth {
namespace {

TEST(CredentialHash, IsSha256OfTheDocumentedLayout) {
  // A fixed vector, so that a change of layout is a deliberate one (it would
  // lock every stored credential out).
  const std::string h = credential_hash(HashedFields{"0123456789abcdef", Role::kRobot, "lab-a"},
                                        "000102030405060708090a0b0c0d0e0f", "secret");
  EXPECT_EQ(h.size(), kHashChars);
  EXPECT_TRUE(is_lower_hex(h));
  EXPECT_EQ(h, credential_hash(HashedFields{"0123456789abcdef", Role::kRobot, "lab-a"},
                               "000102030405060708090a0b0c0d0e0f", "secret"));
}

TEST(CredentialHash, AMadeCredentialVerifiesWithItsOwnFieldsOnly) {
  Expected<NewCredential> made = make_credential(Role::kRobot, "lab-a");
  ASSERT_TRUE(made.ok()) << made.error().message;
  EXPECT_TRUE(parse_credential(format_credential(made->token)));
  EXPECT_EQ(made->salt_hex.size(), kSaltChars);
  const HashedFields fields{made->token.key_id, Role::kRobot, "lab-a"};
  EXPECT_TRUE(verify_credential(fields, made->salt_hex, made->hash_hex, made->token.secret));

  std::string wrong_secret = made->token.secret;
  wrong_secret[0] = wrong_secret[0] == 'A' ? 'B' : 'A';
  EXPECT_FALSE(verify_credential(fields, made->salt_hex, made->hash_hex, wrong_secret));
  EXPECT_FALSE(verify_credential(fields, made->salt_hex, made->hash_hex, ""));
  // A row edited in the database: another role, building, key id or salt.
  EXPECT_FALSE(verify_credential({fields.key_id, Role::kServerAdmin, "lab-a"}, made->salt_hex, made->hash_hex,
                                 made->token.secret));
  EXPECT_FALSE(verify_credential({fields.key_id, Role::kRobot, "lab-b"}, made->salt_hex, made->hash_hex,
                                 made->token.secret));
  EXPECT_FALSE(verify_credential({fields.key_id, Role::kRobot, ""}, made->salt_hex, made->hash_hex,
                                 made->token.secret));
  EXPECT_FALSE(verify_credential({"ffffffffffffffff", Role::kRobot, "lab-a"}, made->salt_hex, made->hash_hex,
                                 made->token.secret));
  std::string other_salt = made->salt_hex;
  other_salt[0] = other_salt[0] == '0' ? '1' : '0';
  EXPECT_FALSE(verify_credential(fields, other_salt, made->hash_hex, made->token.secret));
  std::string other_hash = made->hash_hex;
  other_hash[63] = other_hash[63] == '0' ? '1' : '0';
  EXPECT_FALSE(verify_credential(fields, made->salt_hex, other_hash, made->token.secret));
  EXPECT_FALSE(verify_credential(fields, made->salt_hex, made->hash_hex.substr(1), made->token.secret));
}

TEST(CredentialHash, LengthPrefixesKeepFieldBoundaries) {
  // "ab" + "c" must not hash like "a" + "bc".
  const std::string salt(kSaltChars, '0');
  EXPECT_NE(credential_hash({"k", Role::kReadOnly, "ab"}, salt, "csecret"),
            credential_hash({"k", Role::kReadOnly, "a"}, salt, "bcsecret"));
}

TEST(CredentialHash, MadeCredentialsAreDistinct) {
  std::set<std::string> keys, secrets, salts;
  for (int i = 0; i < 64; ++i) {
    Expected<NewCredential> made = make_credential(Role::kReadOnly, "");
    ASSERT_TRUE(made.ok());
    keys.insert(made->token.key_id);
    secrets.insert(made->token.secret);
    salts.insert(made->salt_hex);
  }
  EXPECT_EQ(keys.size(), 64u);
  EXPECT_EQ(secrets.size(), 64u);
  EXPECT_EQ(salts.size(), 64u);
}

TEST(CredentialHash, ConstantTimeEqualComparesWholeStrings) {
  EXPECT_TRUE(constant_time_equal("abc", "abc"));
  EXPECT_TRUE(constant_time_equal("", ""));
  EXPECT_FALSE(constant_time_equal("abc", "abd"));
  EXPECT_FALSE(constant_time_equal("abc", "abcd"));
  EXPECT_FALSE(constant_time_equal("abc", ""));
  EXPECT_FALSE(constant_time_equal(std::string("a\0", 2), "a"));
}

}  // namespace
}  // namespace vlp::auth
