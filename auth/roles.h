#pragma once
// Who may do what. A credential has one role and, for some roles, the one
// building it is limited to (its scope):
//
// | role         | building  | may                                                                 |
// |--------------|-----------|---------------------------------------------------------------------|
// | robot        | required  | open positioning sessions (Hello) in its building                   |
// | surveyor     | required  | open survey sessions (Hello, mode SURVEY) in its building; survey    |
// |              |           | status / finish (also with upload) / discard of its building         |
// |              |           | (finish and discard only of the survey it started: survey_admin.h)   |
// | read-only    | optional  | map list / download, sessions, stats, survey status                  |
// | map-writer   | optional  | what read-only may, and map upload / delete                          |
// | server-admin | none      | every admin request, including credentials make / list / revoke      |
//
// An optional building limits the role to that building: the map list and
// the sessions list show only it, and a request naming another building is
// refused. stats (server-wide counters) are allowed to every admin role.
// Robot and surveyor credentials cannot send admin requests other than the
// surveyor's survey ones; admin roles cannot open robot sessions. The
// server's bootstrap admin token (config admin_token) is not a role: it may
// only make, list and revoke credentials (server/credential_authenticator.h).
//
// Thread safety: pure functions.

#include <optional>
#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp::auth {

enum class Role {
  kRobot,
  kSurveyor,
  kReadOnly,
  kMapWriter,
  kServerAdmin,
};

// "robot", "surveyor", "read-only", "map-writer", "server-admin".
const char* to_string(Role role);
// The names above; kInvalidArgument naming the accepted ones otherwise.
Expected<Role> parse_role(std::string_view name);

// What a request asks for. Actions with a building name it (the Hello's
// building, the map's, the survey's); the others are server-wide.
enum class Action {
  kPositioningSession,  // Hello, positioning mode
  kSurveySession,       // Hello, survey mode
  kReadMaps,            // map list / download
  kReadSessions,        // sessions
  kReadStats,           // stats
  kWriteMaps,           // map upload / delete
  kReadSurvey,          // survey status
  kFinishSurvey,        // survey finish (with or without upload), survey discard
  kManageCredentials,   // credentials make / list / revoke
};

const char* to_string(Action action);

// A credential's role and scope (empty building: every building, where the
// role allows no building or an optional one).
struct Grant {
  Role role = Role::kReadOnly;
  std::string building;
};

// nullopt if `grant` allows `action` on `building` (empty for server-wide
// actions, and for listings, which the caller filters by grant.building);
// otherwise why not, naming the role, the action and the building.
std::optional<std::string> denial(const Grant& grant, Action action, std::string_view building);

// Whether a role may, must or must not have a building, as the table above
// says; kInvalidArgument naming the role otherwise. Checked when a
// credential is made and when a stored one is read back.
Status check_scope(Role role, std::string_view building);

}  // namespace vlp::auth
