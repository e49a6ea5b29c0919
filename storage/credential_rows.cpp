// MapStore's credentials table (schema migration 5): one row per credential
// with the salted hash of its secret (auth/credential_hash.h). Kept apart
// from the maps' code in map_store.cpp.
#include <algorithm>
#include <string>

#include "auth/credential_hash.h"
#include "auth/credential_token.h"
#include "auth/roles.h"
#include "storage/map_store.h"
#include "storage/sqlite_statement.h"

namespace vlp::storage {
namespace {

using StepResult = Statement::StepResult;

Error at(const std::filesystem::path& path, const Error& error) {
  return Error{error.code, path.string() + ": " + error.message};
}

Error invalid(std::string message) { return make_error(ErrorCode::kInvalidArgument, std::move(message)); }

// Everything a row must satisfy, written or read back.
Status check_row(const CredentialRow& row) {
  if (row.key_id.size() != auth::kKeyIdChars || !auth::is_lower_hex(row.key_id)) {
    return invalid("credential key id must be " + std::to_string(auth::kKeyIdChars) + " lowercase hex digits");
  }
  if (Status s = validate_credential_name(row.name); !s) return s;
  Expected<auth::Role> role = auth::parse_role(row.role);
  if (!role) return invalid("credential '" + row.name + "': " + role.error().message);
  if (!row.building.empty()) {
    if (Status s = validate_building_name(row.building); !s) {
      return invalid("credential '" + row.name + "': " + s.error().message);
    }
  }
  if (Status s = auth::check_scope(*role, row.building); !s) {
    return invalid("credential '" + row.name + "': " + s.error().message);
  }
  if (row.salt_hex.size() != auth::kSaltChars || !auth::is_lower_hex(row.salt_hex)) {
    return invalid("credential '" + row.name + "': salt must be " + std::to_string(auth::kSaltChars) +
                   " lowercase hex digits");
  }
  if (row.hash_hex.size() != auth::kHashChars || !auth::is_lower_hex(row.hash_hex)) {
    return invalid("credential '" + row.name + "': hash must be " + std::to_string(auth::kHashChars) +
                   " lowercase hex digits");
  }
  if (row.revoked_unix_ns < 0 || row.created_unix_ns < 0) {
    return invalid("credential '" + row.name + "': negative time stamp");
  }
  return Status::Ok();
}

constexpr std::string_view kColumns =
    "key_id, name, role, building, salt_hex, hash_hex, created_unix_ns, COALESCE(revoked_unix_ns, 0)";

CredentialRow read_row(const Statement& select) {
  CredentialRow row;
  row.key_id = select.column_text(0);
  row.name = select.column_text(1);
  row.role = select.column_text(2);
  row.building = select.column_text(3);
  row.salt_hex = select.column_text(4);
  row.hash_hex = select.column_text(5);
  row.created_unix_ns = select.column_int64(6);
  row.revoked_unix_ns = select.column_int64(7);
  return row;
}

// The row read back must be one this code could have written.
Expected<CredentialRow> checked(const std::filesystem::path& path, CredentialRow row) {
  if (Status s = check_row(row); !s) {
    return make_error(ErrorCode::kInvalidArgument, path.string() + ": stored credential with key id '" +
                                                       row.key_id + "' is damaged: " + s.error().message);
  }
  return row;
}

Expected<std::optional<CredentialRow>> select_one(sqlite3* db, std::string_view where, std::string_view value) {
  Expected<Statement> select =
      Statement::prepare(db, "SELECT " + std::string(kColumns) + " FROM credentials WHERE " + std::string(where));
  if (!select.ok()) return select.error();
  if (Status s = select->bind(1, value); !s.ok()) return s.error();
  Expected<StepResult> step = select->step();
  if (!step.ok()) return step.error();
  if (*step != StepResult::kRow) return std::optional<CredentialRow>();
  return std::optional<CredentialRow>(read_row(*select));
}

Expected<std::int64_t> count(sqlite3* db, std::string_view sql) {
  Expected<Statement> select = Statement::prepare(db, sql);
  if (!select.ok()) return select.error();
  Expected<StepResult> step = select->step();
  if (!step.ok()) return step.error();
  return *step == StepResult::kRow ? select->column_int64(0) : 0;
}

}  // namespace

Status validate_credential_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxCredentialNameBytes) {
    return invalid("credential name of " + std::to_string(name.size()) + " characters is outside 1.." +
                   std::to_string(kMaxCredentialNameBytes));
  }
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-';
    if (!ok) {
      return invalid("credential name has character " + std::to_string(static_cast<unsigned char>(c)) +
                     " at byte " + std::to_string(i) + "; use letters, digits, '.', '_' and '-'");
    }
  }
  return Status::Ok();
}

Expected<CredentialRow> MapStore::add_credential(const CredentialRow& row) {
  CredentialRow stored = row;
  stored.created_unix_ns = now_unix_ns();
  stored.revoked_unix_ns = 0;
  if (Status s = check_row(stored); !s) return s.error();
  std::lock_guard lock(mutex_);
  Expected<Transaction> transaction = Transaction::begin(db_, Transaction::Mode::kImmediate);
  if (!transaction.ok()) return at(path_, transaction.error());
  Expected<std::int64_t> rows = count(db_, "SELECT COUNT(*) FROM credentials");
  if (!rows.ok()) return at(path_, rows.error());
  if (static_cast<std::uint64_t>(*rows) >= kMaxCredentials) {
    return make_error(ErrorCode::kLimitExceeded, "the store holds " + std::to_string(*rows) +
                                                     " credentials, its limit (kMaxCredentials)");
  }
  // Named errors rather than SQLite's "UNIQUE constraint failed".
  Expected<std::optional<CredentialRow>> same_name = select_one(db_, "name = ?1", stored.name);
  if (!same_name.ok()) return at(path_, same_name.error());
  if (*same_name) {
    return invalid("a credential named '" + stored.name + "' exists" +
                   ((*same_name)->revoked_unix_ns != 0 ? " (revoked; names are not reused)" : "") +
                   "; choose another name");
  }
  Expected<std::optional<CredentialRow>> same_key = select_one(db_, "key_id = ?1", stored.key_id);
  if (!same_key.ok()) return at(path_, same_key.error());
  if (*same_key) return invalid("key id " + stored.key_id + " is in use; make the credential again");
  Expected<Statement> insert = Statement::prepare(
      db_,
      "INSERT INTO credentials (key_id, name, role, building, salt_hex, hash_hex, created_unix_ns) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  if (!insert.ok()) return at(path_, insert.error());
  Status bound = insert->bind_all(std::string_view(stored.key_id), std::string_view(stored.name),
                                  std::string_view(stored.role), std::string_view(stored.building),
                                  std::string_view(stored.salt_hex), std::string_view(stored.hash_hex),
                                  stored.created_unix_ns);
  if (!bound.ok()) return at(path_, bound.error());
  if (Status s = insert->run(); !s.ok()) return at(path_, s.error());
  if (Status s = transaction->commit(); !s.ok()) return at(path_, s.error());
  return stored;
}

Expected<std::optional<CredentialRow>> MapStore::find_credential(std::string_view key_id) {
  if (key_id.size() != auth::kKeyIdChars || !auth::is_lower_hex(key_id)) return std::optional<CredentialRow>();
  std::lock_guard lock(mutex_);
  Expected<std::optional<CredentialRow>> found = select_one(db_, "key_id = ?1", key_id);
  if (!found.ok()) return at(path_, found.error());
  if (!*found) return found;
  Expected<CredentialRow> row = checked(path_, std::move(**found));
  if (!row.ok()) return row.error();
  return std::optional<CredentialRow>(std::move(*row));
}

Expected<std::vector<CredentialRow>> MapStore::list_credentials() {
  std::lock_guard lock(mutex_);
  Expected<Statement> select =
      Statement::prepare(db_, "SELECT " + std::string(kColumns) + " FROM credentials ORDER BY name");
  if (!select.ok()) return at(path_, select.error());
  std::vector<CredentialRow> rows;
  for (;;) {
    Expected<StepResult> step = select->step();
    if (!step.ok()) return at(path_, step.error());
    if (*step != StepResult::kRow) break;
    Expected<CredentialRow> row = checked(path_, read_row(*select));
    if (!row.ok()) return row.error();
    rows.push_back(std::move(*row));
  }
  return rows;
}

Expected<CredentialRow> MapStore::revoke_credential(std::string_view name) {
  if (Status s = validate_credential_name(name); !s) return s.error();
  const std::int64_t now = now_unix_ns();
  std::lock_guard lock(mutex_);
  Expected<Transaction> transaction = Transaction::begin(db_, Transaction::Mode::kImmediate);
  if (!transaction.ok()) return at(path_, transaction.error());
  Expected<Statement> update = Statement::prepare(
      db_, "UPDATE credentials SET revoked_unix_ns = ?2 WHERE name = ?1 AND revoked_unix_ns IS NULL");
  if (!update.ok()) return at(path_, update.error());
  if (Status s = update->bind_all(name, now); !s.ok()) return at(path_, s.error());
  if (Status s = update->run(); !s.ok()) return at(path_, s.error());
  Expected<std::optional<CredentialRow>> row = select_one(db_, "name = ?1", name);
  if (!row.ok()) return at(path_, row.error());
  if (!*row) return make_error(ErrorCode::kNotFound, "no credential is named '" + std::string(name) + "'");
  if (Status s = transaction->commit(); !s.ok()) return at(path_, s.error());
  return std::move(**row);
}

Expected<std::uint64_t> MapStore::revoked_credential_count() {
  std::lock_guard lock(mutex_);
  Expected<std::int64_t> n = count(db_, "SELECT COUNT(*) FROM credentials WHERE revoked_unix_ns IS NOT NULL");
  if (!n.ok()) return at(path_, n.error());
  return static_cast<std::uint64_t>(*n);
}

Expected<std::vector<std::string>> MapStore::revoked_credential_keys() {
  std::lock_guard lock(mutex_);
  Expected<Statement> select =
      Statement::prepare(db_, "SELECT key_id FROM credentials WHERE revoked_unix_ns IS NOT NULL ORDER BY key_id");
  if (!select.ok()) return at(path_, select.error());
  std::vector<std::string> keys;
  for (;;) {
    Expected<StepResult> step = select->step();
    if (!step.ok()) return at(path_, step.error());
    if (*step != StepResult::kRow) break;
    keys.push_back(select->column_text(0));
  }
  return keys;
}

}  // namespace vlp::storage
