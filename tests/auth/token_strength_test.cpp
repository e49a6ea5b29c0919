// Configured tokens: the deploy/ example's placeholders, empty and short
// ones are weak; a generated one is not.
#include "auth/token_strength.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace vlp::auth {
namespace {

TEST(TokenStrength, RefusesEmptyShortAndPlaceholderTokens) {
  EXPECT_TRUE(token_weakness(""));
  EXPECT_TRUE(token_weakness("short-token"));
  EXPECT_TRUE(token_weakness("change-me-admin"));
  EXPECT_TRUE(token_weakness("CHANGE-ME-robots-in-capitals"));
  EXPECT_TRUE(token_weakness("a-long-placeholder-token-0123456789"));
  EXPECT_TRUE(token_weakness("changeme0123456789abcdef"));
  const auto why = token_weakness("change-me-admin");
  ASSERT_TRUE(why);
  EXPECT_EQ(why->find("change-me-admin"), std::string::npos) << "the token itself is not repeated: " << *why;
}

TEST(TokenStrength, AcceptsAGeneratedToken) {
  EXPECT_FALSE(token_weakness("q0B8u1+vS2dF3lq9aPj7mZ0rT4wXy6cE5nH1kL2oI3s="));  // openssl rand -base64 32
  EXPECT_FALSE(token_weakness(std::string(kMinConfiguredTokenChars, 'x')));
}

// The example configuration in deploy/ must be refused as it ships: its
// tokens are there to be replaced.
TEST(TokenStrength, TheDeployExampleTokensAreWeak) {
  const std::filesystem::path file = std::filesystem::path(VLP_SOURCE_DIR) / "deploy" / "vlp-server.json";
  std::ifstream in(file);
  ASSERT_TRUE(in) << file;
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json config = nlohmann::json::parse(text.str());
  int tokens = 0;
  for (const char* key : {"admin_token", "robot_token"}) {
    if (!config.contains(key)) continue;
    ++tokens;
    EXPECT_TRUE(token_weakness(config.at(key).get<std::string>())) << key;
  }
  EXPECT_GE(tokens, 1);
}

}  // namespace
}  // namespace vlp::auth
