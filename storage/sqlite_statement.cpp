#include "storage/sqlite_statement.h"

#include <limits>
#include <utility>

#include <sqlite3.h>

namespace vlp::storage {

Error sqlite_error(sqlite3* db, std::string_view what) {
  const int code = db != nullptr ? sqlite3_extended_errcode(db) : SQLITE_ERROR;
  const char* message = db != nullptr ? sqlite3_errmsg(db) : "no database connection";
  // SQLITE_FULL: the disk (or max_page_count) has no room. Its own code, so
  // that a client is told to free space rather than that the server broke.
  return make_error((code & 0xff) == SQLITE_FULL ? ErrorCode::kStorageFull : ErrorCode::kIoError,
                    std::string(what) + ": " + message + " (SQLite code " + std::to_string(code) + ")");
}

Status exec(sqlite3* db, std::string_view sql, std::string_view what) {
  const std::string text(sql);  // sqlite3_exec wants a NUL-terminated string
  char* message = nullptr;
  const int rc = sqlite3_exec(db, text.c_str(), nullptr, nullptr, &message);
  if (rc == SQLITE_OK) return Status::Ok();
  std::string detail = message != nullptr ? message : sqlite3_errstr(rc);
  sqlite3_free(message);
  return make_error((rc & 0xff) == SQLITE_FULL ? ErrorCode::kStorageFull : ErrorCode::kIoError, std::string(what) + ": " + detail + " (SQLite code " +
                                             std::to_string(sqlite3_extended_errcode(db)) + ")");
}

Expected<Statement> Statement::prepare(sqlite3* db, std::string_view sql) {
  if (sql.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return make_error(ErrorCode::kInternal, "SQL statement too long to prepare");
  }
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt);
    return sqlite_error(db, "preparing '" + std::string(sql) + "'");
  }
  return Statement(db, stmt);
}

Statement::Statement(Statement&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = std::exchange(other.db_, nullptr);
    stmt_ = std::exchange(other.stmt_, nullptr);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Status Statement::check_bind(int rc, int index) {
  if (rc == SQLITE_OK) return Status::Ok();
  return sqlite_error(db_, "binding parameter " + std::to_string(index) + " of '" + sqlite3_sql(stmt_) + "'");
}

Status Statement::bind(int index, std::int64_t value) {
  return check_bind(sqlite3_bind_int64(stmt_, index, value), index);
}

Status Statement::bind(int index, double value) { return check_bind(sqlite3_bind_double(stmt_, index, value), index); }

Status Statement::bind(int index, std::string_view text) {
  // Text comes from validated building names (<= 256 bytes), so the int
  // length cannot overflow; guard anyway, the API takes an int.
  if (text.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    return make_error(ErrorCode::kLimitExceeded, "text parameter " + std::to_string(index) + " too long");
  }
  return check_bind(
      sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT), index);
}

Status Statement::bind_null(int index) { return check_bind(sqlite3_bind_null(stmt_, index), index); }

Expected<Statement::StepResult> Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return StepResult::kRow;
  if (rc == SQLITE_DONE) return StepResult::kDone;
  return sqlite_error(db_, std::string("running '") + sqlite3_sql(stmt_) + "'");
}

Status Statement::run() {
  for (;;) {
    Expected<StepResult> r = step();
    if (!r.ok()) return r.error();
    if (*r == StepResult::kDone) return Status::Ok();
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::column_int64(int index) const { return sqlite3_column_int64(stmt_, index); }
double Statement::column_double(int index) const { return sqlite3_column_double(stmt_, index); }
bool Statement::column_is_null(int index) const { return sqlite3_column_type(stmt_, index) == SQLITE_NULL; }

std::string Statement::column_text(int index) const {
  const unsigned char* text = sqlite3_column_text(stmt_, index);
  const int bytes = sqlite3_column_bytes(stmt_, index);  // after _text, as the docs require
  if (text == nullptr || bytes <= 0) return {};
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes));
}

Expected<Transaction> Transaction::begin(sqlite3* db, Mode mode) {
  const char* sql = mode == Mode::kImmediate ? "BEGIN IMMEDIATE" : "BEGIN DEFERRED";
  if (Status s = exec(db, sql, "starting a transaction"); !s.ok()) return s.error();
  return Transaction(db);
}

Transaction::Transaction(Transaction&& other) noexcept : db_(std::exchange(other.db_, nullptr)) {}

Transaction::~Transaction() {
  if (db_ == nullptr) return;
  // Nothing useful to do if ROLLBACK itself fails: SQLite then rolls back
  // on its own when the connection closes or the next transaction begins.
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

Status Transaction::commit() {
  if (db_ == nullptr) return make_error(ErrorCode::kInternal, "commit of a finished transaction");
  Status s = exec(db_, "COMMIT", "committing");
  // After a failed COMMIT the transaction may still be open (e.g. BUSY);
  // leave db_ set so the destructor rolls it back.
  if (s.ok()) db_ = nullptr;
  return s;
}

}  // namespace vlp::storage
