#pragma once
// Buildings' LED maps in one SQLite file (WAL mode, foreign keys on).
//
// Every upload replaces a building's map in ONE transaction and gives it the
// next version number; a crash at any moment (process killed, power lost)
// leaves either the previous map or the new one, never a mixture. Old
// versions keep their metadata (LED count, when they were current) as
// history; only the current version's LEDs are stored. Versions of a
// building never repeat, also across a delete and a new upload, so a server
// that caches "version N" can never mistake a new map for its old one.
//
// Thread safety: a MapStore is internally serialised (one connection behind
// a mutex); every method may be called from any thread. Several processes
// may open the same file: SQLite's locking and the busy timeout order them,
// and change_counter() sees their commits too.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"
#include "core/led_map.h"
#include "core/robot_localizer.h"
#include "storage/survey_checkpoint.h"

struct sqlite3;

namespace vlp::storage {

// A building name: non-empty, at most this many bytes (the map-file
// format's and the wire's bound).
inline constexpr std::size_t kMaxBuildingNameBytes = 256;
// A robot id: as the wire's Hello bounds it.
inline constexpr std::size_t kMaxRobotIdBytes = 128;
// How long a call waits for another process's write lock before kIoError.
inline constexpr int kDefaultBusyTimeoutMs = 5000;
inline constexpr int kMaxBusyTimeoutMs = 600000;

struct MapSummary {
  std::string building;
  std::uint64_t version = 0;
  std::size_t led_count = 0;
  std::int64_t updated_unix_ns = 0;  // when this version became current
};

struct VersionedMap {
  LedMap map;
  std::uint64_t version = 0;
  std::int64_t updated_unix_ns = 0;
};

// One entry of a building's history, oldest first.
struct MapVersionRecord {
  std::uint64_t version = 0;
  std::size_t led_count = 0;
  std::int64_t created_unix_ns = 0;
  std::int64_t retired_unix_ns = 0;  // 0 while current; else when replaced or deleted
};

// Points inside put_map's transaction, for crash tests that kill the
// process there (tests/storage/crash_test.cpp). Production code leaves the
// hook empty.
enum class PutStep {
  kTransactionBegun,
  kOldVersionRetired,  // the previous version is marked retired and its LEDs deleted
  kVersionRecorded,    // the new map_versions row is written
  kHalfLedsWritten,
  kAllLedsWritten,
  kCommitted,
};

// One robot's row of the robot_learning table.
struct RobotLearningRow {
  std::string building;
  std::string robot_id;
  RobotLearning learning;
};

// One row of the credentials table (schema migration 5): what the server
// needs to verify a presented token (auth/credential_hash.h) and to say who
// it belongs to. The secret itself is never stored.
inline constexpr std::size_t kMaxCredentialNameBytes = 64;
// A bound on the table, so that a script gone wrong cannot fill the disk
// with credentials: make refuses beyond it.
inline constexpr std::size_t kMaxCredentials = 100000;

struct CredentialRow {
  std::string key_id;    // 16 lowercase hex digits, the token's public part
  std::string name;      // 1..kMaxCredentialNameBytes of [A-Za-z0-9._-], unique
  std::string role;      // an auth/roles.h role name
  std::string building;  // empty: not limited to one building
  std::string salt_hex;  // 32 lowercase hex digits
  std::string hash_hex;  // 64 lowercase hex digits
  std::int64_t created_unix_ns = 0;
  std::int64_t revoked_unix_ns = 0;  // 0 while valid
};

struct MapStoreOptions {
  int busy_timeout_ms = kDefaultBusyTimeoutMs;
  // Wall clock for version times; tests pin it. Empty: the system clock.
  std::function<std::int64_t()> now_unix_ns;
  // Called at each PutStep while put_map runs (with the store's lock held).
  std::function<void(PutStep)> put_step_hook;
};

class MapStore {
 public:
  // Opens (creating if absent) the database file and brings its schema up
  // to date. The parent folder must exist. Errors: kIoError naming the path
  // and SQLite's message (unwritable, not a database, corrupt, locked past
  // the busy timeout); kInvalidArgument for a schema newer than this build
  // knows (the file was written by a newer vlp) or bad options.
  static Expected<std::unique_ptr<MapStore>> open(const std::filesystem::path& path,
                                                  const MapStoreOptions& options = {});

  ~MapStore();
  MapStore(const MapStore&) = delete;
  MapStore& operator=(const MapStore&) = delete;

  // Validates (core validate(map, options) plus the building name), then
  // atomically replaces the building's map with it as the next version.
  // Errors: kInvalidArgument / kLimitExceeded naming the LED ids or the
  // name (nothing is written), kIoError from SQLite.
  Expected<MapSummary> put_map(const LedMap& map, const MapValidationOptions& options = {});

  // The building's current map, its version and when it was uploaded; LEDs
  // in upload order. kNotFound if the building has no map.
  Expected<VersionedMap> get_map(std::string_view building);

  // Every building that has a map, ordered by name.
  Expected<std::vector<MapSummary>> list_maps();

  // A building's versions, oldest first, including deleted ones.
  // kNotFound if the building never had a map.
  Expected<std::vector<MapVersionRecord>> map_history(std::string_view building);

  // Removes the building's current map (its history stays). kNotFound if
  // it has none.
  Status delete_map(std::string_view building);

  // The current version alone: one indexed row, cheap enough to poll.
  // kNotFound if the building has no map.
  Expected<std::uint64_t> map_version(std::string_view building);

  // A number that grows with every put_map and delete_map committed to
  // this file by any connection or process. A server polls it and reloads
  // its maps only when it moved: one single-row read.
  Expected<std::uint64_t> change_counter();

  // What a robot's localizer learnt about it (robot_learning table),
  // replacing the robot's previous row in one statement. Errors:
  // kInvalidArgument for a name out of bounds or a learning that fails
  // validate() (nothing is written), kIoError from SQLite.
  Status put_robot_learning(std::string_view building, std::string_view robot_id, const RobotLearning& learning);
  // Several robots' rows in one transaction: all or none (the first row that
  // fails its checks names itself, and nothing is written).
  Status put_robot_learnings(std::span<const RobotLearningRow> rows);
  // The robot's last stored learning, nullopt if none. A stored row that no
  // longer passes validate() (written by hand, or by a bug) is kInvalidArgument.
  Expected<std::optional<RobotLearning>> get_robot_learning(std::string_view building, std::string_view robot_id);

  // Credentials (credential_rows.cpp). add_credential checks the row's
  // fields (formats, the role's building scope) and writes it with
  // created_unix_ns = now; a name or key id in use (also by a revoked
  // credential) is kInvalidArgument naming it, more than kMaxCredentials
  // rows kLimitExceeded.
  Expected<CredentialRow> add_credential(const CredentialRow& row);
  // The row with that key id, nullopt if none. A stored row that does not
  // pass the same checks (edited by hand) is kInvalidArgument.
  Expected<std::optional<CredentialRow>> find_credential(std::string_view key_id);
  // Every row, revoked ones too, ordered by name.
  Expected<std::vector<CredentialRow>> list_credentials();
  // Marks the named credential revoked now and returns its row; kNotFound
  // if no credential has that name. Revoking a revoked one changes nothing
  // and returns it as it was.
  Expected<CredentialRow> revoke_credential(std::string_view name);
  // How many credentials are revoked: it only grows (rows are never
  // deleted), so a server polls it to notice another process's revocation.
  Expected<std::uint64_t> revoked_credential_count();
  // The key ids of every revoked credential.
  Expected<std::vector<std::string>> revoked_credential_keys();

  // Survey checkpoints (storage/survey_checkpoint.h, table surveys and its
  // rows). Every append and every drop of one call in ONE transaction: a
  // process killed at any moment leaves the checkpoints as they were before
  // the call or after it, never part of it. Errors: kInvalidArgument for a
  // header out of bounds or rows not after the stored ones (nothing is
  // written), kIoError from SQLite (nothing is written).
  Status write_survey_checkpoints(std::span<const SurveyCheckpointAppend> appends,
                                  std::span<const std::uint64_t> dropped_survey_ids);
  // Every checkpoint, whole, by survey id. One whose rows do not fit together
  // (a frame's light count, a camera that fails validate()) is not returned:
  // its building and why go into `refused`, and its rows stay for a person
  // to look at until a new survey of the building replaces them.
  Expected<LoadedSurveys> load_survey_checkpoints();

  // The schema version the file is at (after open, the newest this build
  // knows).
  int schema_version() const { return schema_version_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  MapStore(sqlite3* db, std::filesystem::path path, MapStoreOptions options, int schema_version);

  std::int64_t now_unix_ns() const;
  void reached(PutStep step) const;

  std::mutex mutex_;  // guards db_: one statement at a time on the connection
  sqlite3* db_;       // owned; closed in the destructor
  const std::filesystem::path path_;
  const MapStoreOptions options_;
  const int schema_version_;
};

// Checks a credential's name (1..kMaxCredentialNameBytes of [A-Za-z0-9._-]:
// it is typed on command lines and printed in logs).
Status validate_credential_name(std::string_view name);

// Checks a building name: non-empty, at most kMaxBuildingNameBytes, no
// control characters (it ends up in logs and file names).
Status validate_building_name(std::string_view building);

}  // namespace vlp::storage
