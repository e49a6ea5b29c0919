// The read credential of the JSON API: the one function that decides.
#include "server/http_auth.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(HttpAuth, BearerTokens) {
  EXPECT_EQ(bearer_token("Bearer abc"), "abc");
  EXPECT_EQ(bearer_token("bearer  abc "), "abc");
  EXPECT_EQ(bearer_token("BEARER abc"), "abc");
  EXPECT_EQ(bearer_token("Basic YWJj"), "");
  EXPECT_EQ(bearer_token("Bearer"), "");
  EXPECT_EQ(bearer_token("Bearer "), "");
  EXPECT_EQ(bearer_token("Bearerabc"), "");
}

TEST(HttpAuth, TheAdminTokenReadsEveryBuilding) {
  ServerConfig config;
  config.admin_token = "s3cret-admin";
  EXPECT_EQ(check_read_credential("Bearer s3cret-admin", "lab-a", config), ReadAccess::kGranted);
  EXPECT_EQ(check_read_credential("Bearer s3cret-admin", "", config), ReadAccess::kGranted);
  EXPECT_EQ(check_read_credential("", "lab-a", config), ReadAccess::kMissing);
  EXPECT_EQ(check_read_credential("Basic czNjcmV0", "lab-a", config), ReadAccess::kMalformed);
  EXPECT_EQ(check_read_credential("Bearer s3cret-admiN", "lab-a", config), ReadAccess::kDenied);
  EXPECT_EQ(check_read_credential("Bearer s3cret-admin-and-more", "lab-a", config), ReadAccess::kDenied);
  config.robot_token = "robots";
  EXPECT_EQ(check_read_credential("Bearer robots", "lab-a", config), ReadAccess::kDenied)
      << "a robot token reads nothing";
}

}  // namespace
}  // namespace vlp::server
