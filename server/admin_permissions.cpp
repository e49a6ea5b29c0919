#include "server/admin_permissions.h"

namespace vlp::server {
namespace {

Refusal denied(std::string message) { return Refusal{v1::RESULT_CODE_PERMISSION_DENIED, std::move(message), 0, false}; }

}  // namespace

std::optional<AdminAsk> what_it_asks(const v1::AdminRequest& request) {
  using auth::Action;
  switch (request.request_case()) {
    case v1::AdminRequest::kMapPut: return AdminAsk{Action::kWriteMaps, request.map_put().map().building()};
    case v1::AdminRequest::kMapGet: return AdminAsk{Action::kReadMaps, request.map_get().building()};
    case v1::AdminRequest::kMapList: return AdminAsk{Action::kReadMaps, ""};
    case v1::AdminRequest::kMapDelete: return AdminAsk{Action::kWriteMaps, request.map_delete().building()};
    case v1::AdminRequest::kSessions: return AdminAsk{Action::kReadSessions, ""};
    case v1::AdminRequest::kStats: return AdminAsk{Action::kReadStats, ""};
    case v1::AdminRequest::kSurveyStatus: return AdminAsk{Action::kReadSurvey, request.survey_status().building()};
    case v1::AdminRequest::kSurveyFinish: return AdminAsk{Action::kFinishSurvey, request.survey_finish().building()};
    case v1::AdminRequest::kSurveyDiscard:
      return AdminAsk{Action::kFinishSurvey, request.survey_discard().building()};
    case v1::AdminRequest::kCredentialMake:
    case v1::AdminRequest::kCredentialList:
    case v1::AdminRequest::kCredentialRevoke: return AdminAsk{Action::kManageCredentials, ""};
    case v1::AdminRequest::REQUEST_NOT_SET: break;
  }
  return std::nullopt;
}

std::optional<Refusal> check_admin_permission(const Principal& who, const v1::AdminRequest& request) {
  const std::optional<AdminAsk> ask = what_it_asks(request);
  if (!ask) return std::nullopt;  // the handler answers "names no request"
  switch (who.kind) {
    case Principal::Kind::kBootstrapAdminToken:
      if (ask->action == auth::Action::kManageCredentials) return std::nullopt;
      return denied(std::string("the bootstrap admin token may only make, list and revoke credentials, not ") +
                    auth::to_string(ask->action) +
                    "; make a credential with it (vlp-admin credentials make --role server-admin --name NAME) "
                    "and use that");
    case Principal::Kind::kSharedRobotToken: return denied("the shared robot token cannot send admin requests");
    case Principal::Kind::kCredential: break;
  }
  if (std::optional<std::string> why = auth::denial(who.grant, ask->action, ask->building)) {
    return denied("credential '" + who.name + "': " + *why);
  }
  return std::nullopt;
}

std::string listing_scope(const Principal& who) {
  return who.kind == Principal::Kind::kCredential ? who.grant.building : std::string();
}

}  // namespace vlp::server
