// Who may read the JSON API (server/http_auth.h): the one function that
// decides, against credentials in an in-memory store.
#include "server/http_auth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/credential_authenticator.h"
#include "tests/server/fake_credentials.h"

namespace vlp::server {
namespace {

using ::testing::HasSubstr;
using test_support::FakeCredentials;

constexpr const char* kBootstrap = "bootstrap-admin-token-for-tests";
constexpr const char* kShared = "legacy-shared-robot-token-tests";

TEST(HttpAuth, BearerTokens) {
  EXPECT_EQ(bearer_token("Bearer abc"), "abc");
  EXPECT_EQ(bearer_token("bearer  abc "), "abc");
  EXPECT_EQ(bearer_token("BEARER abc"), "abc");
  EXPECT_EQ(bearer_token("Basic YWJj"), "");
  EXPECT_EQ(bearer_token("Bearer"), "");
  EXPECT_EQ(bearer_token("Bearer "), "");
  EXPECT_EQ(bearer_token("Bearerabc"), "");
}

class HttpReadCredential : public ::testing::Test {
 protected:
  ReadDecision read(const std::string& token, auth::Action action, const std::string& building) {
    return check_read_credential(token.empty() ? "" : "Bearer " + token, action, building, authenticator_);
  }
  std::shared_ptr<FakeCredentials> store_ = std::make_shared<FakeCredentials>();
  CredentialAuthenticator authenticator_{kBootstrap, kShared, store_};
};

TEST_F(HttpReadCredential, AReadOnlyCredentialOfABuildingReadsThatBuildingOnly) {
  const std::string reader = store_->make("lab-a-reader", auth::Role::kReadOnly, "lab-a");
  ReadDecision map = read(reader, auth::Action::kReadMaps, "lab-a");
  EXPECT_EQ(map.access, ReadAccess::kGranted) << map.message;
  EXPECT_EQ(map.scope, "lab-a");
  EXPECT_EQ(read(reader, auth::Action::kReadSessions, "lab-a").access, ReadAccess::kGranted);
  // A listing across buildings is allowed, and shown filtered to its scope.
  ReadDecision listing = read(reader, auth::Action::kReadMaps, "");
  EXPECT_EQ(listing.access, ReadAccess::kGranted);
  EXPECT_EQ(listing.scope, "lab-a");
  ReadDecision other = read(reader, auth::Action::kReadSessions, "lab-b");
  EXPECT_EQ(other.access, ReadAccess::kForbidden);
  EXPECT_THAT(other.message, HasSubstr("lab-b"));
}

TEST_F(HttpReadCredential, AnUnscopedReaderAndTheAdminRolesReadEveryBuilding) {
  for (auto [name, role] : {std::pair{"reader", auth::Role::kReadOnly}, std::pair{"writer", auth::Role::kMapWriter},
                            std::pair{"admin", auth::Role::kServerAdmin}}) {
    const std::string token = store_->make(name, role, "");
    ReadDecision d = read(token, auth::Action::kReadSessions, "lab-b");
    EXPECT_EQ(d.access, ReadAccess::kGranted) << name << ": " << d.message;
    EXPECT_EQ(d.scope, "") << name;
  }
}

TEST_F(HttpReadCredential, RobotsSurveyorsAndTheConfiguredTokensReadNothing) {
  const std::string robot = store_->make("lab-a-robots", auth::Role::kRobot, "lab-a");
  const std::string surveyor = store_->make("lab-a-surveyor", auth::Role::kSurveyor, "lab-a");
  for (const std::string& token : {robot, surveyor, std::string(kBootstrap), std::string(kShared)}) {
    ReadDecision d = read(token, auth::Action::kReadMaps, "lab-a");
    EXPECT_EQ(d.access, ReadAccess::kForbidden) << token << ": " << d.message;
    EXPECT_FALSE(d.message.empty());
  }
}

TEST_F(HttpReadCredential, WrongAndMissingCredentialsAreToldApart) {
  const std::string reader = store_->make("reader", auth::Role::kReadOnly, "");
  EXPECT_EQ(read("", auth::Action::kReadMaps, "lab-a").access, ReadAccess::kMissing);
  EXPECT_EQ(check_read_credential("Basic czNjcmV0", auth::Action::kReadMaps, "lab-a", authenticator_).access,
            ReadAccess::kMalformed);
  std::string wrong_secret = reader;
  wrong_secret.back() = wrong_secret.back() == 'A' ? 'B' : 'A';
  EXPECT_EQ(read(wrong_secret, auth::Action::kReadMaps, "lab-a").access, ReadAccess::kDenied);
  EXPECT_EQ(read("no-such-token-at-all", auth::Action::kReadMaps, "lab-a").access, ReadAccess::kDenied);
  ASSERT_TRUE(store_->revoke("reader").ok());
  EXPECT_EQ(read(reader, auth::Action::kReadMaps, "lab-a").access, ReadAccess::kDenied) << "revoked";
}

TEST_F(HttpReadCredential, AnUnreadableStoreIsUnavailableNotAWrongGuess) {
  const std::string reader = store_->make("reader", auth::Role::kReadOnly, "");
  store_->set_failing(true);
  ReadDecision d = read(reader, auth::Action::kReadMaps, "lab-a");
  EXPECT_EQ(d.access, ReadAccess::kUnavailable) << d.message;
}

}  // namespace
}  // namespace vlp::server
