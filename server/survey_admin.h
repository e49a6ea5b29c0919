#pragma once
// The admin side of a survey: SurveyStatusGet (what the building's survey
// has so far), SurveyDiscard (ends it without a map) and SurveyFinish (the solver of calibration/ over it, the same
// call `vlp-admin calibrate` makes, with the same report and map file;
// with upload the map becomes the building's next version through
// store_and_publish and the survey ends). Runs on the admin pool, like
// every admin request: the solver and the store must stall neither the I/O
// thread nor positioning. The solver works on a copy of the survey
// (SurveyState::finish), so the robot may go on feeding it meanwhile. An
// ended survey's checkpoint is dropped before the reply. A surveyor
// credential finishes or discards only a survey it started itself
// (survey_owner.h); the roles allowed to do either at all, and in which
// building, are admin_permissions.h's, checked before these run.
//
// Thread safety: safe to call concurrently.

#include "server/authenticator.h"
#include "server/server_context.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

// Each sets reply's result (and message), and on success its payload.
void answer_survey_status(const v1::SurveyStatusGet& request, ServerContext& context, v1::AdminReply& reply);
// `who` sent the request (its permission already checked).
void answer_survey_finish(const v1::SurveyFinish& request, const Principal& who, ServerContext& context,
                          v1::AdminReply& reply);
// Ends the survey without a map; the reply holds its last status.
void answer_survey_discard(const v1::SurveyDiscard& request, const Principal& who, ServerContext& context,
                           v1::AdminReply& reply);

}  // namespace vlp::server
