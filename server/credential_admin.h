#pragma once
// The admin side of credentials: CredentialMake (a new credential: its
// token is in the reply and nowhere else), CredentialList (every row, no
// secret), CredentialRevoke (marks the row revoked and ends the live
// sessions admitted with it at once; server/revocation_watch.h does the
// same for revocations by another process). Runs on the worker pool, like
// every admin request. The caller has checked that the sender may
// (admin_permissions.h).
//
// Thread safety: safe to call concurrently.

#include <string>

#include "server/server_context.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::server {

// Each sets reply's result (and message), and on success its payload.
// `by` names the sender in the log.
void answer_credential_make(const v1::CredentialMake& request, const std::string& by, ServerContext& context,
                            v1::AdminReply& reply);
void answer_credential_list(ServerContext& context, v1::AdminReply& reply);
void answer_credential_revoke(const v1::CredentialRevoke& request, const std::string& by, ServerContext& context,
                              v1::AdminReply& reply);

// The message a session gets when its credential is revoked.
std::string revoked_session_message(const std::string& credential_name);

}  // namespace vlp::server
