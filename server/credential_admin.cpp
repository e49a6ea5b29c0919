#include "server/credential_admin.h"

#include <spdlog/spdlog.h>

#include "auth/credential_hash.h"
#include "auth/credential_token.h"
#include "auth/roles.h"

namespace vlp::server {
namespace {

void fail(v1::AdminReply& reply, v1::ResultCode code, std::string message) {
  reply.set_result(code);
  reply.set_message(std::move(message));
}

// Store errors: the caller's mistakes (a name in use, a bad field, too many)
// are INVALID_VALUE; a full disk is STORAGE_FULL; other disk errors INTERNAL.
v1::ResultCode code_for(const Error& error) {
  switch (error.code) {
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kLimitExceeded:
    case ErrorCode::kNotFound: return v1::RESULT_CODE_INVALID_VALUE;
    case ErrorCode::kStorageFull: return v1::RESULT_CODE_STORAGE_FULL;
    default: return v1::RESULT_CODE_INTERNAL;
  }
}

void fill_info(const storage::CredentialRow& row, v1::CredentialInfo* out) {
  out->set_name(row.name);
  out->set_role(row.role);
  out->set_building(row.building);
  out->set_key_id(row.key_id);
  out->set_created_unix_ns(row.created_unix_ns);
  out->set_revoked_unix_ns(row.revoked_unix_ns);
}

std::string describe(const storage::CredentialRow& row) {
  return "'" + row.name + "' (" + row.role + (row.building.empty() ? "" : " of '" + row.building + "'") +
         ", key id " + row.key_id + ")";
}

bool have_store(ServerContext& context, v1::AdminReply& reply) {
  if (context.credentials) return true;
  fail(reply, v1::RESULT_CODE_INTERNAL, "this server has no credential store");
  return false;
}

}  // namespace

std::string revoked_session_message(const std::string& credential_name) {
  return "credential '" + credential_name + "' has been revoked; the session ends";
}

void answer_credential_make(const v1::CredentialMake& request, const std::string& by, ServerContext& context,
                            v1::AdminReply& reply) {
  if (!have_store(context, reply)) return;
  if (Status s = storage::validate_credential_name(request.name()); !s) {
    return fail(reply, v1::RESULT_CODE_INVALID_VALUE, "CredentialMake.name: " + s.error().message);
  }
  Expected<auth::Role> role = auth::parse_role(request.role());
  if (!role) return fail(reply, v1::RESULT_CODE_INVALID_VALUE, "CredentialMake.role: " + role.error().message);
  if (!request.building().empty()) {
    if (Status s = storage::validate_building_name(request.building()); !s) {
      return fail(reply, v1::RESULT_CODE_INVALID_VALUE, "CredentialMake.building: " + s.error().message);
    }
  }
  if (Status s = auth::check_scope(*role, request.building()); !s) {
    return fail(reply, v1::RESULT_CODE_INVALID_VALUE, "CredentialMake: " + s.error().message);
  }
  Expected<auth::NewCredential> made = auth::make_credential(*role, request.building());
  if (!made) return fail(reply, v1::RESULT_CODE_INTERNAL, made.error().message);
  storage::CredentialRow row;
  row.key_id = made->token.key_id;
  row.name = request.name();
  row.role = auth::to_string(*role);
  row.building = request.building();
  row.salt_hex = made->salt_hex;
  row.hash_hex = made->hash_hex;
  Expected<storage::CredentialRow> stored = context.credentials->add(row);
  if (!stored) return fail(reply, code_for(stored.error()), stored.error().message);
  // The token itself never reaches the log.
  spdlog::info("admin: credential {} made by {}", describe(*stored), by);
  v1::CredentialMade* out = reply.mutable_credential_made();
  fill_info(*stored, out->mutable_credential());
  out->set_token(auth::format_credential(made->token));
  reply.set_result(v1::RESULT_CODE_OK);
}

void answer_credential_list(ServerContext& context, v1::AdminReply& reply) {
  if (!have_store(context, reply)) return;
  Expected<std::vector<storage::CredentialRow>> rows = context.credentials->list();
  if (!rows) return fail(reply, code_for(rows.error()), rows.error().message);
  v1::CredentialListReply* out = reply.mutable_credential_list();
  for (const storage::CredentialRow& row : *rows) fill_info(row, out->add_credentials());
  reply.set_result(v1::RESULT_CODE_OK);
}

void answer_credential_revoke(const v1::CredentialRevoke& request, const std::string& by, ServerContext& context,
                              v1::AdminReply& reply) {
  if (!have_store(context, reply)) return;
  Expected<storage::CredentialRow> revoked = context.credentials->revoke(request.name());
  if (!revoked) return fail(reply, code_for(revoked.error()), revoked.error().message);
  // At once here; revocations by another process reach the sessions through
  // the revocation watch.
  const std::size_t ended = context.sessions.end_sessions_of(revoked->key_id, revoked_session_message(revoked->name));
  spdlog::info("admin: credential {} revoked by {}; {} live session(s) end", describe(*revoked), by, ended);
  fill_info(*revoked, reply.mutable_credential());
  reply.set_result(v1::RESULT_CODE_OK);
}

}  // namespace vlp::server
