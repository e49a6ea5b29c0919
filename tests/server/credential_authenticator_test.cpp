// The authenticator against an in-memory credential source: which
// credentials admit which Hello, which identify an admin, and the codes of
// the refusals; and the admin request permissions per role.
#include "server/credential_authenticator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auth/credential_hash.h"
#include "server/admin_permissions.h"
#include "server/session_registry.h"
#include "tests/server/fake_credentials.h"

namespace vlp::server {
namespace {

using ::testing::HasSubstr;
using test_support::FakeCredentials;

constexpr const char* kBootstrap = "bootstrap-admin-token-for-tests";
constexpr const char* kShared = "legacy-shared-robot-token-tests";

v1::ResultCode code_of(const Authentication& a) {
  if (const auto* r = std::get_if<Refusal>(&a)) return r->code;
  return v1::RESULT_CODE_OK;
}

std::string message_of(const Authentication& a) {
  if (const auto* r = std::get_if<Refusal>(&a)) return r->message;
  return "";
}

class Authenticator : public ::testing::Test {
 protected:
  std::shared_ptr<FakeCredentials> store_ = std::make_shared<FakeCredentials>();
  CredentialAuthenticator auth_{kBootstrap, "", store_};
};

TEST_F(Authenticator, ARobotCredentialAdmitsPositioningInItsBuildingOnly) {
  const std::string token = store_->make("lab-a-robots", auth::Role::kRobot, "lab-a");
  const Authentication ok = auth_.admit_robot(token, "lab-a", v1::SESSION_MODE_POSITIONING);
  ASSERT_EQ(code_of(ok), v1::RESULT_CODE_OK) << message_of(ok);
  const Principal& p = std::get<Principal>(ok);
  EXPECT_EQ(p.kind, Principal::Kind::kCredential);
  EXPECT_EQ(p.name, "lab-a-robots");
  EXPECT_FALSE(p.key_id.empty());
  EXPECT_EQ(code_of(auth_.admit_robot(token, "", v1::SESSION_MODE_UNSPECIFIED)), v1::RESULT_CODE_PERMISSION_DENIED);

  const Authentication other = auth_.admit_robot(token, "lab-b", v1::SESSION_MODE_POSITIONING);
  EXPECT_EQ(code_of(other), v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_THAT(message_of(other), HasSubstr("'lab-b'"));
  EXPECT_TRUE(std::get<Refusal>(other).fatal);
  EXPECT_EQ(code_of(auth_.admit_robot(token, "lab-a", v1::SESSION_MODE_SURVEY)), v1::RESULT_CODE_PERMISSION_DENIED);
}

TEST_F(Authenticator, ASurveyorCredentialAdmitsSurveysOfItsBuilding) {
  const std::string token = store_->make("lab-a-survey", auth::Role::kSurveyor, "lab-a");
  EXPECT_EQ(code_of(auth_.admit_robot(token, "lab-a", v1::SESSION_MODE_SURVEY)), v1::RESULT_CODE_OK);
  EXPECT_EQ(code_of(auth_.admit_robot(token, "lab-b", v1::SESSION_MODE_SURVEY)), v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_EQ(code_of(auth_.admit_robot(token, "lab-a", v1::SESSION_MODE_POSITIONING)),
            v1::RESULT_CODE_PERMISSION_DENIED);
}

TEST_F(Authenticator, WrongUnknownMalformedAndMissingCredentialsFailAlike) {
  const std::string token = store_->make("lab-a-robots", auth::Role::kRobot, "lab-a");
  std::string wrong = token;
  wrong.back() = wrong.back() == 'A' ? 'B' : 'A';
  std::string unknown = token;
  unknown[5] = unknown[5] == 'a' ? 'b' : 'a';  // another key id
  for (const std::string& bad : {wrong, unknown, token.substr(0, token.size() - 1), std::string("vlp1.x"),
                                 std::string("guess"), std::string()}) {
    const Authentication a = auth_.admit_robot(bad, "lab-a", v1::SESSION_MODE_POSITIONING);
    EXPECT_EQ(code_of(a), v1::RESULT_CODE_AUTHENTICATION_FAILED) << bad;
    EXPECT_THAT(message_of(a), ::testing::Not(HasSubstr("lab-a-robots"))) << "names nothing before the secret matched";
  }
  EXPECT_THAT(message_of(auth_.admit_robot("", "lab-a", v1::SESSION_MODE_POSITIONING)), HasSubstr("no credentials"));
}

TEST_F(Authenticator, ARevokedCredentialIsRefusedByName) {
  const std::string token = store_->make("lab-a-robots", auth::Role::kRobot, "lab-a");
  ASSERT_TRUE(store_->revoke("lab-a-robots").ok());
  const Authentication a = auth_.admit_robot(token, "lab-a", v1::SESSION_MODE_POSITIONING);
  EXPECT_EQ(code_of(a), v1::RESULT_CODE_AUTHENTICATION_FAILED);
  EXPECT_THAT(message_of(a), HasSubstr("'lab-a-robots' has been revoked"));
  EXPECT_EQ(code_of(auth_.identify_admin(token)), v1::RESULT_CODE_AUTHENTICATION_FAILED);
}

TEST_F(Authenticator, AnUnreadableStoreIsInternalNotAWrongSecret) {
  const std::string token = store_->make("lab-a-robots", auth::Role::kRobot, "lab-a");
  store_->set_failing(true);
  EXPECT_EQ(code_of(auth_.admit_robot(token, "lab-a", v1::SESSION_MODE_POSITIONING)), v1::RESULT_CODE_INTERNAL);
}

TEST_F(Authenticator, TheBootstrapTokenIsAnAdminThatOpensNoRobotSession) {
  const Authentication admin = auth_.identify_admin(kBootstrap);
  ASSERT_EQ(code_of(admin), v1::RESULT_CODE_OK);
  EXPECT_EQ(std::get<Principal>(admin).kind, Principal::Kind::kBootstrapAdminToken);
  EXPECT_EQ(code_of(auth_.admit_robot(kBootstrap, "lab-a", v1::SESSION_MODE_POSITIONING)),
            v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_EQ(code_of(auth_.identify_admin(std::string(kBootstrap) + "x")), v1::RESULT_CODE_AUTHENTICATION_FAILED);
}

TEST(AuthenticatorTokens, TheSharedRobotTokenWorksOnlyWhenConfiguredAndOnlyForRobots) {
  auto store = std::make_shared<FakeCredentials>();
  CredentialAuthenticator without(kBootstrap, "", store);
  EXPECT_EQ(code_of(without.admit_robot(kShared, "lab-a", v1::SESSION_MODE_POSITIONING)),
            v1::RESULT_CODE_AUTHENTICATION_FAILED);
  EXPECT_EQ(code_of(without.admit_robot("", "lab-a", v1::SESSION_MODE_POSITIONING)),
            v1::RESULT_CODE_AUTHENTICATION_FAILED) << "an empty robot token admits nobody";
  CredentialAuthenticator with(kBootstrap, kShared, store);
  const Authentication any = with.admit_robot(kShared, "any-building", v1::SESSION_MODE_SURVEY);
  ASSERT_EQ(code_of(any), v1::RESULT_CODE_OK);
  EXPECT_EQ(std::get<Principal>(any).kind, Principal::Kind::kSharedRobotToken);
  EXPECT_TRUE(std::get<Principal>(any).key_id.empty());
  EXPECT_EQ(code_of(with.identify_admin(kShared)), v1::RESULT_CODE_PERMISSION_DENIED);
  CredentialAuthenticator no_store(kBootstrap, "", nullptr);
  EXPECT_EQ(code_of(no_store.admit_robot(store->make("x", auth::Role::kRobot, "lab-a"), "lab-a",
                                         v1::SESSION_MODE_POSITIONING)),
            v1::RESULT_CODE_AUTHENTICATION_FAILED);
}

// ---- admin request permissions ------------------------------------------------

Principal credential(auth::Role role, std::string building = "") {
  return Principal{Principal::Kind::kCredential, auth::Grant{role, std::move(building)}, "c", "0123456789abcdef"};
}

v1::AdminRequest map_put(const std::string& building) {
  v1::AdminRequest r;
  r.mutable_map_put()->mutable_map()->set_building(building);
  return r;
}

bool permitted(const Principal& who, const v1::AdminRequest& request) {
  return !check_admin_permission(who, request).has_value();
}

TEST(AdminPermissions, TheBootstrapTokenOnlyManagesCredentials) {
  const Principal bootstrap{Principal::Kind::kBootstrapAdminToken, {}, "bootstrap admin token", ""};
  v1::AdminRequest make;
  make.mutable_credential_make()->set_name("x");
  v1::AdminRequest list;
  list.mutable_credential_list();
  v1::AdminRequest revoke;
  revoke.mutable_credential_revoke()->set_name("x");
  EXPECT_TRUE(permitted(bootstrap, make));
  EXPECT_TRUE(permitted(bootstrap, list));
  EXPECT_TRUE(permitted(bootstrap, revoke));
  v1::AdminRequest stats;
  stats.mutable_stats();
  const std::optional<Refusal> denied = check_admin_permission(bootstrap, stats);
  ASSERT_TRUE(denied);
  EXPECT_EQ(denied->code, v1::RESULT_CODE_PERMISSION_DENIED);
  EXPECT_THAT(denied->message, HasSubstr("only make, list and revoke credentials"));
  EXPECT_FALSE(permitted(bootstrap, map_put("lab-a")));
}

TEST(AdminPermissions, RolesAndBuildingsAsTheTableSays) {
  v1::AdminRequest list;
  list.mutable_map_list();
  v1::AdminRequest stats;
  stats.mutable_stats();
  v1::AdminRequest finish;
  finish.mutable_survey_finish()->set_building("lab-a");
  v1::AdminRequest make;
  make.mutable_credential_make();

  EXPECT_FALSE(permitted(credential(auth::Role::kReadOnly), map_put("lab-a")));
  EXPECT_TRUE(permitted(credential(auth::Role::kReadOnly), list));
  EXPECT_TRUE(permitted(credential(auth::Role::kReadOnly, "lab-a"), stats));
  EXPECT_TRUE(permitted(credential(auth::Role::kMapWriter, "lab-a"), map_put("lab-a")));
  EXPECT_FALSE(permitted(credential(auth::Role::kMapWriter, "lab-a"), map_put("lab-b")));
  EXPECT_TRUE(permitted(credential(auth::Role::kSurveyor, "lab-a"), finish));
  EXPECT_FALSE(permitted(credential(auth::Role::kSurveyor, "lab-b"), finish));
  EXPECT_FALSE(permitted(credential(auth::Role::kMapWriter), finish));
  EXPECT_FALSE(permitted(credential(auth::Role::kRobot, "lab-a"), list));
  EXPECT_FALSE(permitted(credential(auth::Role::kMapWriter), make));
  EXPECT_TRUE(permitted(credential(auth::Role::kServerAdmin), make));
  EXPECT_TRUE(permitted(credential(auth::Role::kServerAdmin), map_put("anything")));
  EXPECT_EQ(listing_scope(credential(auth::Role::kReadOnly, "lab-a")), "lab-a");
  EXPECT_EQ(listing_scope(credential(auth::Role::kServerAdmin)), "");
  const Principal shared{Principal::Kind::kSharedRobotToken, {}, "shared robot token", ""};
  EXPECT_FALSE(permitted(shared, list));
}

// ---- the registry's side of a revocation ------------------------------------

class FakeSession final : public SessionHandle {
 public:
  bool describe(v1::SessionInfo&) const override { return false; }
  void shut_down() override {}
  void end_for_revoked_credential(std::string message) override { ended.push_back(std::move(message)); }
  std::vector<std::string> ended;
};

TEST(SessionRegistryCredentials, EndsTheSessionsOfARevokedKeyAndRefusesLateAttaches) {
  SessionRegistry registry;
  auto a = std::make_shared<FakeSession>();
  auto b = std::make_shared<FakeSession>();
  auto c = std::make_shared<FakeSession>();
  const std::uint64_t ia = registry.add(a);
  const std::uint64_t ib = registry.add(b);
  const std::uint64_t ic = registry.add(c);
  EXPECT_TRUE(registry.attach_credential(ia, "aaaaaaaaaaaaaaaa"));
  EXPECT_TRUE(registry.attach_credential(ib, "bbbbbbbbbbbbbbbb"));
  EXPECT_EQ(registry.end_sessions_of("aaaaaaaaaaaaaaaa", "revoked"), 1u);
  EXPECT_THAT(a->ended, ::testing::ElementsAre("revoked"));
  EXPECT_TRUE(b->ended.empty());
  EXPECT_EQ(registry.end_sessions_of("aaaaaaaaaaaaaaaa", "revoked"), 0u) << "told once";
  // A Hello that checked the store just before the revocation attaches after it.
  EXPECT_FALSE(registry.attach_credential(ic, "aaaaaaaaaaaaaaaa"));
}

}  // namespace
}  // namespace vlp::server
