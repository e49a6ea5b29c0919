// The token text: vlp1.<16 hex>.<43 base64url>, nothing else.
#include "auth/credential_token.h"

#include <gtest/gtest.h>

namespace vlp::auth {
namespace {

const std::string kKey = "0123456789abcdef";
const std::string kSecret = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmn-_0";  // 43

TEST(CredentialToken, FormatsAndParsesBack) {
  ASSERT_EQ(kSecret.size(), kSecretChars);
  const std::string text = format_credential({kKey, kSecret});
  EXPECT_EQ(text, "vlp1." + kKey + "." + kSecret);
  EXPECT_EQ(text.size(), kTokenChars);
  const auto parsed = parse_credential(text);
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->key_id, kKey);
  EXPECT_EQ(parsed->secret, kSecret);
  EXPECT_TRUE(looks_like_credential(text));
  EXPECT_FALSE(looks_like_credential("demo-robot-token"));
}

TEST(CredentialToken, RefusesAnythingNotExactlyOneToken) {
  const std::string good = format_credential({kKey, kSecret});
  EXPECT_FALSE(parse_credential(""));
  EXPECT_FALSE(parse_credential("vlp1."));
  EXPECT_FALSE(parse_credential(good + "x"));             // trailing
  EXPECT_FALSE(parse_credential(" " + good.substr(1)));   // leading
  EXPECT_FALSE(parse_credential("vlp2." + good.substr(5)));
  EXPECT_FALSE(parse_credential("vlp1.0123456789ABCDEF." + kSecret));  // upper-case hex
  EXPECT_FALSE(parse_credential("vlp1.0123456789abcdeg." + kSecret));  // not hex
  EXPECT_FALSE(parse_credential("vlp1.0123456789abcdef:" + kSecret));  // separator
  std::string bad_secret = good;
  bad_secret[kTokenChars - 1] = '=';  // padding is not base64url's
  EXPECT_FALSE(parse_credential(bad_secret));
  std::string nul = good;
  nul[kTokenChars - 2] = '\0';
  EXPECT_FALSE(parse_credential(nul));
}

TEST(CredentialToken, EncodesAsRfc4648Base64UrlAndHex) {
  EXPECT_EQ(to_base64url(""), "");
  EXPECT_EQ(to_base64url("f"), "Zg");
  EXPECT_EQ(to_base64url("fo"), "Zm8");
  EXPECT_EQ(to_base64url("foo"), "Zm9v");
  EXPECT_EQ(to_base64url("foob"), "Zm9vYg");
  EXPECT_EQ(to_base64url(std::string("\xfb\xff", 2)), "-_8");
  EXPECT_EQ(to_lower_hex(std::string("\x00\x7f\xff", 3)), "007fff");
  EXPECT_TRUE(is_lower_hex("00ff"));
  EXPECT_FALSE(is_lower_hex("00FF"));
}

}  // namespace
}  // namespace vlp::auth
