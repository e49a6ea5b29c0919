#include "auth/roles.h"

#include <array>
#include <utility>

namespace vlp::auth {
namespace {

constexpr std::array<std::pair<Role, const char*>, 5> kRoleNames{{
    {Role::kRobot, "robot"},
    {Role::kSurveyor, "surveyor"},
    {Role::kReadOnly, "read-only"},
    {Role::kMapWriter, "map-writer"},
    {Role::kServerAdmin, "server-admin"},
}};

enum class Scope { kRequired, kOptional, kNone };

Scope scope_of(Role role) {
  switch (role) {
    case Role::kRobot:
    case Role::kSurveyor: return Scope::kRequired;
    case Role::kReadOnly:
    case Role::kMapWriter: return Scope::kOptional;
    case Role::kServerAdmin: return Scope::kNone;
  }
  return Scope::kNone;
}

bool role_allows(Role role, Action action) {
  switch (role) {
    case Role::kRobot: return action == Action::kPositioningSession;
    case Role::kSurveyor:
      return action == Action::kSurveySession || action == Action::kReadSurvey || action == Action::kFinishSurvey;
    case Role::kReadOnly:
      return action == Action::kReadMaps || action == Action::kReadSessions || action == Action::kReadStats ||
             action == Action::kReadSurvey;
    case Role::kMapWriter: return role_allows(Role::kReadOnly, action) || action == Action::kWriteMaps;
    case Role::kServerAdmin:
      // Admin requests only: a person's credential should not also be a
      // robot's, so that revoking a robot never locks out an operator.
      return action != Action::kPositioningSession && action != Action::kSurveySession;
  }
  return false;
}

}  // namespace

const char* to_string(Role role) {
  for (const auto& [r, name] : kRoleNames) {
    if (r == role) return name;
  }
  return "unknown-role";
}

Expected<Role> parse_role(std::string_view name) {
  for (const auto& [r, known] : kRoleNames) {
    if (name == known) return r;
  }
  std::string accepted;
  for (const auto& [r, known] : kRoleNames) accepted += (accepted.empty() ? "" : ", ") + std::string(known);
  return make_error(ErrorCode::kInvalidArgument, "role '" + std::string(name) + "' is not one of " + accepted);
}

const char* to_string(Action action) {
  switch (action) {
    case Action::kPositioningSession: return "open a positioning session";
    case Action::kSurveySession: return "open a survey session";
    case Action::kReadMaps: return "read maps";
    case Action::kReadSessions: return "list sessions";
    case Action::kReadStats: return "read server statistics";
    case Action::kWriteMaps: return "upload or delete maps";
    case Action::kReadSurvey: return "read survey status";
    case Action::kFinishSurvey: return "finish or discard surveys";
    case Action::kManageCredentials: return "make, list or revoke credentials";
  }
  return "do an unknown action";
}

std::optional<std::string> denial(const Grant& grant, Action action, std::string_view building) {
  if (!role_allows(grant.role, action)) {
    return std::string("a ") + to_string(grant.role) + " credential may not " + to_string(action);
  }
  // Actions on one building must name the credential's; listings and
  // server-wide reads name none (the caller filters listings).
  const bool names_a_building = action == Action::kPositioningSession || action == Action::kSurveySession ||
                                action == Action::kWriteMaps || action == Action::kReadSurvey ||
                                action == Action::kFinishSurvey;
  if (!grant.building.empty() && building != grant.building && (names_a_building || !building.empty())) {
    return std::string("a ") + to_string(grant.role) + " credential of building '" + grant.building +
           "' may not " + to_string(action) + " in building '" + std::string(building) + "'";
  }
  return std::nullopt;
}

Status check_scope(Role role, std::string_view building) {
  switch (scope_of(role)) {
    case Scope::kRequired:
      if (building.empty()) {
        return make_error(ErrorCode::kInvalidArgument,
                          std::string("a ") + to_string(role) + " credential needs a building");
      }
      break;
    case Scope::kNone:
      if (!building.empty()) {
        return make_error(ErrorCode::kInvalidArgument, std::string("a ") + to_string(role) +
                                                           " credential covers every building; it takes none (got '" +
                                                           std::string(building) + "')");
      }
      break;
    case Scope::kOptional: break;
  }
  return Status::Ok();
}

}  // namespace vlp::auth
