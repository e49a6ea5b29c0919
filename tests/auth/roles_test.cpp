// The role table of auth/roles.h, row by row, and the building scopes.
#include "auth/roles.h"

#include <gtest/gtest.h>

namespace vlp::auth {
namespace {

bool allowed(Role role, std::string scope, Action action, std::string_view building = "") {
  return !denial(Grant{role, std::move(scope)}, action, building).has_value();
}

TEST(Roles, NamesRoundTripAndUnknownNamesListTheKnownOnes) {
  for (Role r : {Role::kRobot, Role::kSurveyor, Role::kReadOnly, Role::kMapWriter, Role::kServerAdmin}) {
    Expected<Role> parsed = parse_role(to_string(r));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, r);
  }
  Expected<Role> bad = parse_role("admin");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("server-admin"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(parse_role("Robot").ok());  // exact names only
}

TEST(Roles, RobotOnlyPositionsInItsBuilding) {
  EXPECT_TRUE(allowed(Role::kRobot, "lab-a", Action::kPositioningSession, "lab-a"));
  EXPECT_FALSE(allowed(Role::kRobot, "lab-a", Action::kPositioningSession, "lab-b"));
  EXPECT_FALSE(allowed(Role::kRobot, "lab-a", Action::kSurveySession, "lab-a"));
  EXPECT_FALSE(allowed(Role::kRobot, "lab-a", Action::kReadMaps));
  EXPECT_FALSE(allowed(Role::kRobot, "lab-a", Action::kReadStats));
  const auto why = denial(Grant{Role::kRobot, "lab-a"}, Action::kPositioningSession, "lab-b");
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("'lab-a'"), std::string::npos) << *why;
  EXPECT_NE(why->find("'lab-b'"), std::string::npos) << *why;
}

TEST(Roles, SurveyorSurveysItsBuildingAndFinishesItsSurvey) {
  EXPECT_TRUE(allowed(Role::kSurveyor, "lab-a", Action::kSurveySession, "lab-a"));
  EXPECT_TRUE(allowed(Role::kSurveyor, "lab-a", Action::kReadSurvey, "lab-a"));
  EXPECT_TRUE(allowed(Role::kSurveyor, "lab-a", Action::kFinishSurvey, "lab-a"));
  EXPECT_FALSE(allowed(Role::kSurveyor, "lab-a", Action::kFinishSurvey, "lab-b"));
  EXPECT_FALSE(allowed(Role::kSurveyor, "lab-a", Action::kPositioningSession, "lab-a"));
  EXPECT_FALSE(allowed(Role::kSurveyor, "lab-a", Action::kWriteMaps, "lab-a"));
  EXPECT_FALSE(allowed(Role::kSurveyor, "lab-a", Action::kManageCredentials));
}

TEST(Roles, ReadOnlyReadsAndWritesNothing) {
  for (Action a : {Action::kReadMaps, Action::kReadSessions, Action::kReadStats, Action::kReadSurvey}) {
    EXPECT_TRUE(allowed(Role::kReadOnly, "", a, "lab-a")) << to_string(a);
  }
  for (Action a : {Action::kWriteMaps, Action::kFinishSurvey, Action::kManageCredentials, Action::kPositioningSession,
                   Action::kSurveySession}) {
    EXPECT_FALSE(allowed(Role::kReadOnly, "", a, "lab-a")) << to_string(a);
  }
  EXPECT_FALSE(allowed(Role::kReadOnly, "lab-a", Action::kReadMaps, "lab-b"));
  EXPECT_TRUE(allowed(Role::kReadOnly, "lab-a", Action::kReadStats));  // server-wide: no building named
}

TEST(Roles, MapWriterWritesMapsOfItsScope) {
  EXPECT_TRUE(allowed(Role::kMapWriter, "", Action::kWriteMaps, "any"));
  EXPECT_TRUE(allowed(Role::kMapWriter, "lab-a", Action::kWriteMaps, "lab-a"));
  EXPECT_FALSE(allowed(Role::kMapWriter, "lab-a", Action::kWriteMaps, "lab-b"));
  EXPECT_TRUE(allowed(Role::kMapWriter, "lab-a", Action::kReadMaps, "lab-a"));
  EXPECT_FALSE(allowed(Role::kMapWriter, "", Action::kFinishSurvey, "lab-a"));
  EXPECT_FALSE(allowed(Role::kMapWriter, "", Action::kManageCredentials));
}

TEST(Roles, ServerAdminAdministersEverythingButOpensNoRobotSession) {
  for (Action a : {Action::kReadMaps, Action::kReadSessions, Action::kReadStats, Action::kWriteMaps,
                   Action::kReadSurvey, Action::kFinishSurvey, Action::kManageCredentials}) {
    EXPECT_TRUE(allowed(Role::kServerAdmin, "", a, "lab-a")) << to_string(a);
  }
  EXPECT_FALSE(allowed(Role::kServerAdmin, "", Action::kPositioningSession, "lab-a"));
  EXPECT_FALSE(allowed(Role::kServerAdmin, "", Action::kSurveySession, "lab-a"));
}

TEST(Roles, ScopesAreRequiredOptionalOrNone) {
  EXPECT_FALSE(check_scope(Role::kRobot, "").ok());
  EXPECT_TRUE(check_scope(Role::kRobot, "lab-a").ok());
  EXPECT_FALSE(check_scope(Role::kSurveyor, "").ok());
  EXPECT_TRUE(check_scope(Role::kReadOnly, "").ok());
  EXPECT_TRUE(check_scope(Role::kReadOnly, "lab-a").ok());
  EXPECT_TRUE(check_scope(Role::kMapWriter, "").ok());
  EXPECT_TRUE(check_scope(Role::kServerAdmin, "").ok());
  EXPECT_FALSE(check_scope(Role::kServerAdmin, "lab-a").ok());
}

}  // namespace
}  // namespace vlp::auth
