#pragma once
// The map store's schema as an ordered list of migration steps. A file
// records the number of the last step applied in schema_version; opening it
// applies the steps after that one, each in its own transaction together
// with the new number, so a crash between steps leaves a file at a known
// version that the next open continues from.
//
// Steps are append-only: once released, a step's SQL never changes (files
// in the field already ran it); a change to the schema is a new step.
//
// Thread safety: none; called by MapStore::open before the store is shared.

#include <span>
#include <string_view>

#include "core/expected.h"

struct sqlite3;

namespace vlp::storage {

struct Migration {
  int version;  // 1, 2, ...: the schema version after this step
  std::string_view description;
  std::string_view sql;
};

// The steps, in order.
std::span<const Migration> migrations();
int latest_schema_version();

// Creates schema_version if needed and applies the missing steps. Returns
// the version the file is at afterwards. kInvalidArgument if the file is
// newer than this build (a newer vlp wrote it: refuse rather than guess).
Expected<int> migrate(sqlite3* db);

}  // namespace vlp::storage
