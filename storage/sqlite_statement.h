#pragma once
// Small RAII wrappers over the sqlite3 C API, internal to the storage
// module: a prepared statement that finalizes itself, and helpers that turn
// SQLite result codes into Status with sqlite3_errmsg in the message.
//
// Thread safety: none; a statement belongs to one connection, which the
// caller serialises (MapStore holds its mutex around every use).

#include <cstdint>
#include <string>
#include <string_view>

#include "core/expected.h"

struct sqlite3;
struct sqlite3_stmt;

namespace vlp::storage {

// kIoError "<what>: <sqlite3_errmsg> (SQLite code N)".
Error sqlite_error(sqlite3* db, std::string_view what);

// Runs SQL that returns no rows (may hold several statements).
Status exec(sqlite3* db, std::string_view sql, std::string_view what);

class Statement {
 public:
  // Prepares one statement; the error names `sql`.
  static Expected<Statement> prepare(sqlite3* db, std::string_view sql);

  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Parameters are 1-based, as in SQLite. Text is copied (SQLITE_TRANSIENT)
  // so the caller's buffer need not outlive the statement.
  Status bind(int index, std::int64_t value);
  Status bind(int index, double value);
  Status bind(int index, std::string_view text);
  Status bind_null(int index);
  // Binds the arguments to parameters 1, 2, ... in order, stopping at the
  // first failure. Pass std::int64_t, double or std::string_view exactly:
  // other integer types would be ambiguous between the overloads.
  template <typename... Args>
  Status bind_all(const Args&... args) {
    Status result;
    int index = 0;
    ((result = result.ok() ? bind(++index, args) : result), ...);
    return result;
  }

  enum class StepResult { kRow, kDone };
  // Advances; an error carries SQLite's message and the statement's SQL.
  Expected<StepResult> step();
  // Steps to completion, for statements that return no rows.
  Status run();
  // Ready to run again with new bindings.
  void reset();

  std::int64_t column_int64(int index) const;
  double column_double(int index) const;
  std::string column_text(int index) const;
  bool column_is_null(int index) const;

 private:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Status check_bind(int rc, int index);

  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN on construction via begin(); ROLLBACK in the destructor unless
// commit() succeeded, so every early return leaves the database as it was.
class Transaction {
 public:
  enum class Mode {
    kDeferred,   // readers: a consistent snapshot from the first read on
    kImmediate,  // writers: take the write lock now, so no upgrade can fail with SQLITE_BUSY mid-way
  };
  static Expected<Transaction> begin(sqlite3* db, Mode mode);

  Transaction(Transaction&& other) noexcept;
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  Status commit();

 private:
  explicit Transaction(sqlite3* db) : db_(db) {}
  sqlite3* db_ = nullptr;  // null once committed, rolled back, or moved from
};

}  // namespace vlp::storage
