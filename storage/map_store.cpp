#include "storage/map_store.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include <sqlite3.h>

#include "storage/schema_migrations.h"
#include "storage/sqlite_statement.h"

namespace vlp::storage {
namespace {

using StepResult = Statement::StepResult;

Error not_found(std::string_view building) {
  return make_error(ErrorCode::kNotFound, "building '" + std::string(building) + "' has no map");
}

// Prefixes errors with the file, so a server log line says which database.
Error at(const std::filesystem::path& path, const Error& error) {
  return Error{error.code, path.string() + ": " + error.message};
}

struct CurrentVersion {
  std::int64_t building_id = 0;
  std::uint64_t version = 0;
  std::int64_t created_unix_ns = 0;
  std::size_t led_count = 0;
};

// The building's current version, or kNotFound. Callers hold a transaction
// when they go on to read its LEDs, so both come from one snapshot.
Expected<CurrentVersion> current_version(sqlite3* db, std::string_view building) {
  Expected<Statement> select = Statement::prepare(
      db,
      "SELECT b.id, b.current_version, v.created_unix_ns, v.led_count FROM buildings b"
      " JOIN map_versions v ON v.building_id = b.id AND v.version = b.current_version"
      " WHERE b.name = ?1");
  if (!select.ok()) return select.error();
  if (Status s = select->bind(1, building); !s.ok()) return s.error();
  Expected<StepResult> row = select->step();
  if (!row.ok()) return row.error();
  if (*row != StepResult::kRow) return not_found(building);
  return CurrentVersion{select->column_int64(0), static_cast<std::uint64_t>(select->column_int64(1)),
                        select->column_int64(2), static_cast<std::size_t>(select->column_int64(3))};
}

// The first column of the first row of a PRAGMA that answers with text.
Expected<std::string> pragma_text(sqlite3* db, std::string_view sql) {
  Expected<Statement> pragma = Statement::prepare(db, sql);
  if (!pragma.ok()) return pragma.error();
  Expected<StepResult> row = pragma->step();
  if (!row.ok()) return row.error();
  if (*row != StepResult::kRow) return std::string();
  return pragma->column_text(0);
}

Status bump_change_counter(sqlite3* db) {
  return exec(db, "UPDATE store_state SET change_counter = change_counter + 1 WHERE id = 1",
              "bumping the change counter");
}

Status retire_current(sqlite3* db, std::int64_t building_id, std::int64_t now_ns) {
  Expected<Statement> retire = Statement::prepare(
      db,
      "UPDATE map_versions SET retired_unix_ns = ?2 WHERE building_id = ?1 AND retired_unix_ns IS NULL");
  if (!retire.ok()) return retire.error();
  if (Status s = retire->bind_all(building_id, now_ns); !s.ok()) return s;
  if (Status s = retire->run(); !s.ok()) return s;
  // Only the current version's LEDs are kept; history keeps its metadata.
  Expected<Statement> drop = Statement::prepare(db, "DELETE FROM leds WHERE building_id = ?1");
  if (!drop.ok()) return drop.error();
  if (Status s = drop->bind(1, building_id); !s.ok()) return s;
  return drop->run();
}

}  // namespace

Status validate_building_name(std::string_view building) {
  if (building.empty()) return make_error(ErrorCode::kInvalidArgument, "building name is empty");
  if (building.size() > kMaxBuildingNameBytes) {
    return make_error(ErrorCode::kLimitExceeded, "building name is " + std::to_string(building.size()) +
                                                     " bytes, more than " + std::to_string(kMaxBuildingNameBytes));
  }
  for (std::size_t i = 0; i < building.size(); ++i) {
    const auto c = static_cast<unsigned char>(building[i]);
    if (c < 0x20 || c == 0x7f) {
      return make_error(ErrorCode::kInvalidArgument,
                        "building name has control character " + std::to_string(c) + " at byte " + std::to_string(i));
    }
  }
  return Status::Ok();
}

Expected<std::unique_ptr<MapStore>> MapStore::open(const std::filesystem::path& path, const MapStoreOptions& options) {
  if (options.busy_timeout_ms < 0 || options.busy_timeout_ms > kMaxBusyTimeoutMs) {
    return make_error(ErrorCode::kInvalidArgument, "busy_timeout_ms " + std::to_string(options.busy_timeout_ms) +
                                                       " outside 0.." + std::to_string(kMaxBusyTimeoutMs));
  }
  sqlite3* raw = nullptr;
  // NOMUTEX: the store serialises its own use of the connection.
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                                 nullptr);
  std::unique_ptr<sqlite3, int (*)(sqlite3*)> db(raw, sqlite3_close_v2);
  if (rc != SQLITE_OK) return at(path, sqlite_error(raw, "opening the map store"));
  sqlite3_extended_result_codes(db.get(), 1);
  sqlite3_busy_timeout(db.get(), options.busy_timeout_ms);

  // The first statement reads the file header: a file that is not a
  // database fails here with "file is not a database".
  // WAL: readers (the server's sessions) never block the one writer.
  // synchronous=FULL: an upload that was acknowledged survives power loss;
  // map writes are rare, so the extra fsync costs nothing that matters.
  // foreign_keys is per connection and off by default in SQLite.
  // journal_mode answers with the mode it got: a file on a filesystem
  // without shared memory stays in rollback mode, still atomic but with
  // readers blocking the writer. Refused so nobody is surprised later.
  Expected<std::string> mode = pragma_text(db.get(), "PRAGMA journal_mode = WAL");
  if (!mode.ok()) return at(path, mode.error());
  if (*mode != "wal") {
    return make_error(ErrorCode::kIoError, path.string() + ": could not switch to WAL journal mode (got '" + *mode + "')");
  }
  for (const char* pragma : {"PRAGMA synchronous = FULL", "PRAGMA foreign_keys = ON"}) {
    if (Status s = exec(db.get(), pragma, pragma); !s.ok()) return at(path, s.error());
  }
  // A damaged file (bad pages, broken indexes) is found at open, not in the
  // middle of a robot's session.
  Expected<std::string> check = pragma_text(db.get(), "PRAGMA quick_check");
  if (!check.ok()) return at(path, check.error());
  if (*check != "ok") {
    return make_error(ErrorCode::kIoError, path.string() + ": the database is damaged: " + *check);
  }

  Expected<int> version = migrate(db.get());
  if (!version.ok()) return at(path, version.error());
  return std::unique_ptr<MapStore>(new MapStore(db.release(), path, options, *version));
}

MapStore::MapStore(sqlite3* db, std::filesystem::path path, MapStoreOptions options, int schema_version)
    : db_(db), path_(std::move(path)), options_(std::move(options)), schema_version_(schema_version) {}

MapStore::~MapStore() { sqlite3_close_v2(db_); }

std::int64_t MapStore::now_unix_ns() const {
  if (options_.now_unix_ns) return options_.now_unix_ns();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void MapStore::reached(PutStep step) const {
  if (options_.put_step_hook) options_.put_step_hook(step);
}

Expected<MapSummary> MapStore::put_map(const LedMap& map, const MapValidationOptions& options) {
  // Everything is checked before the transaction starts, so a refused map
  // writes nothing and holds no lock.
  if (Status s = validate_building_name(map.building); !s.ok()) return s.error();
  if (Status s = validate(map, options); !s.ok()) return s.error();

  std::lock_guard lock(mutex_);
  const std::int64_t now_ns = now_unix_ns();
  Expected<Transaction> tx = Transaction::begin(db_, Transaction::Mode::kImmediate);
  if (!tx.ok()) return at(path_, tx.error());
  reached(PutStep::kTransactionBegun);

  Expected<Statement> upsert = Statement::prepare(
      db_,
      "INSERT INTO buildings (name) VALUES (?1) ON CONFLICT(name) DO UPDATE SET name = name"
      " RETURNING id, latest_version");
  if (!upsert.ok()) return at(path_, upsert.error());
  if (Status s = upsert->bind(1, map.building); !s.ok()) return at(path_, s.error());
  Expected<StepResult> row = upsert->step();
  if (!row.ok()) return at(path_, row.error());
  if (*row != StepResult::kRow) return make_error(ErrorCode::kInternal, "building upsert returned no row");
  const std::int64_t building_id = upsert->column_int64(0);
  const std::int64_t version = upsert->column_int64(1) + 1;
  if (Status s = upsert->run(); !s.ok()) return at(path_, s.error());  // finish RETURNING

  if (Status s = retire_current(db_, building_id, now_ns); !s.ok()) return at(path_, s.error());
  reached(PutStep::kOldVersionRetired);

  Expected<Statement> record = Statement::prepare(
      db_, "INSERT INTO map_versions (building_id, version, led_count, created_unix_ns) VALUES (?1, ?2, ?3, ?4)");
  if (!record.ok()) return at(path_, record.error());
  if (Status s = record->bind_all(building_id, version, static_cast<std::int64_t>(map.leds.size()), now_ns);
      !s.ok()) {
    return at(path_, s.error());
  }
  if (Status s = record->run(); !s.ok()) return at(path_, s.error());
  reached(PutStep::kVersionRecorded);

  Expected<Statement> insert = Statement::prepare(
      db_,
      "INSERT INTO leds (building_id, version, ordinal, led_id, frequency_hz, x_m, y_m, z_m, diameter_m)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  if (!insert.ok()) return at(path_, insert.error());
  for (std::size_t i = 0; i < map.leds.size(); ++i) {
    const Led& led = map.leds[i];
    if (Status s = insert->bind_all(building_id, version, static_cast<std::int64_t>(i),
                                    static_cast<std::int64_t>(led.id), led.frequency_hz, led.position_m.x(),
                                    led.position_m.y(), led.position_m.z(), led.diameter_m);
        !s.ok()) {
      return at(path_, s.error());
    }
    if (Status s = insert->run(); !s.ok()) return at(path_, s.error());
    insert->reset();
    if (i + 1 == map.leds.size() / 2) reached(PutStep::kHalfLedsWritten);
  }
  reached(PutStep::kAllLedsWritten);

  Expected<Statement> make_current = Statement::prepare(
      db_, "UPDATE buildings SET current_version = ?2, latest_version = ?2 WHERE id = ?1");
  if (!make_current.ok()) return at(path_, make_current.error());
  if (Status s = make_current->bind_all(building_id, version); !s.ok()) return at(path_, s.error());
  if (Status s = make_current->run(); !s.ok()) return at(path_, s.error());
  if (Status s = bump_change_counter(db_); !s.ok()) return at(path_, s.error());
  if (Status s = tx->commit(); !s.ok()) return at(path_, s.error());
  reached(PutStep::kCommitted);
  return MapSummary{map.building, static_cast<std::uint64_t>(version), map.leds.size(), now_ns};
}

Expected<VersionedMap> MapStore::get_map(std::string_view building) {
  std::lock_guard lock(mutex_);
  // One read transaction: the version row and its LEDs from one snapshot,
  // even while another process uploads.
  Expected<Transaction> tx = Transaction::begin(db_, Transaction::Mode::kDeferred);
  if (!tx.ok()) return at(path_, tx.error());
  Expected<CurrentVersion> current = current_version(db_, building);
  if (!current.ok()) return current.error().code == ErrorCode::kNotFound ? current.error() : at(path_, current.error());
  if (current->led_count > kMaxLedsPerMap) {
    return make_error(ErrorCode::kInternal, path_.string() + ": stored map of '" + std::string(building) + "' claims " +
                                                std::to_string(current->led_count) + " LEDs, more than " +
                                                std::to_string(kMaxLedsPerMap));
  }

  VersionedMap out;
  out.map.building = std::string(building);
  out.version = current->version;
  out.updated_unix_ns = current->created_unix_ns;
  out.map.leds.reserve(current->led_count);

  Expected<Statement> select = Statement::prepare(
      db_,
      "SELECT led_id, frequency_hz, x_m, y_m, z_m, diameter_m FROM leds"
      " WHERE building_id = ?1 AND version = ?2 ORDER BY ordinal");
  if (!select.ok()) return at(path_, select.error());
  if (Status s = select->bind_all(current->building_id, static_cast<std::int64_t>(current->version)); !s.ok()) {
    return at(path_, s.error());
  }
  for (;;) {
    Expected<StepResult> row = select->step();
    if (!row.ok()) return at(path_, row.error());
    if (*row == StepResult::kDone) break;
    if (out.map.leds.size() >= current->led_count) {
      return make_error(ErrorCode::kInternal, path_.string() + ": map of '" + std::string(building) + "' version " +
                                                  std::to_string(current->version) + " has more LEDs than the " +
                                                  std::to_string(current->led_count) + " recorded");
    }
    Led led;
    led.id = static_cast<std::uint32_t>(select->column_int64(0));
    led.frequency_hz = select->column_double(1);
    led.position_m = Eigen::Vector3d(select->column_double(2), select->column_double(3), select->column_double(4));
    led.diameter_m = select->column_double(5);
    out.map.leds.push_back(led);
  }
  // Same-view spacing depends on options the uploader chose; re-check only
  // what any stored map must satisfy (ids unique, values in range), so a
  // damaged file is reported instead of handed to the solvers.
  if (out.map.leds.size() != current->led_count) {
    return make_error(ErrorCode::kInternal, path_.string() + ": map of '" + std::string(building) + "' version " +
                                                std::to_string(current->version) + " should have " +
                                                std::to_string(current->led_count) + " LEDs but has " +
                                                std::to_string(out.map.leds.size()));
  }
  if (Status s = validate(out.map, MapValidationOptions{0.0, 0.0}); !s.ok()) {
    return make_error(ErrorCode::kInternal, path_.string() + ": stored map is damaged: " + s.error().message);
  }
  return out;
}

Expected<std::vector<MapSummary>> MapStore::list_maps() {
  std::lock_guard lock(mutex_);
  Expected<Statement> select = Statement::prepare(
      db_,
      "SELECT b.name, b.current_version, v.led_count, v.created_unix_ns FROM buildings b"
      " JOIN map_versions v ON v.building_id = b.id AND v.version = b.current_version ORDER BY b.name");
  if (!select.ok()) return at(path_, select.error());
  std::vector<MapSummary> out;
  for (;;) {
    Expected<StepResult> row = select->step();
    if (!row.ok()) return at(path_, row.error());
    if (*row == StepResult::kDone) break;
    out.push_back(MapSummary{select->column_text(0), static_cast<std::uint64_t>(select->column_int64(1)),
                             static_cast<std::size_t>(select->column_int64(2)), select->column_int64(3)});
  }
  return out;
}

Expected<std::vector<MapVersionRecord>> MapStore::map_history(std::string_view building) {
  std::lock_guard lock(mutex_);
  Expected<Statement> select = Statement::prepare(
      db_,
      "SELECT v.version, v.led_count, v.created_unix_ns, v.retired_unix_ns FROM map_versions v"
      " JOIN buildings b ON b.id = v.building_id WHERE b.name = ?1 ORDER BY v.version");
  if (!select.ok()) return at(path_, select.error());
  if (Status s = select->bind(1, building); !s.ok()) return at(path_, s.error());
  std::vector<MapVersionRecord> out;
  for (;;) {
    Expected<StepResult> row = select->step();
    if (!row.ok()) return at(path_, row.error());
    if (*row == StepResult::kDone) break;
    out.push_back(MapVersionRecord{static_cast<std::uint64_t>(select->column_int64(0)),
                                   static_cast<std::size_t>(select->column_int64(1)), select->column_int64(2),
                                   select->column_is_null(3) ? 0 : select->column_int64(3)});
  }
  if (out.empty()) {
    return make_error(ErrorCode::kNotFound, "building '" + std::string(building) + "' never had a map");
  }
  return out;
}

Status MapStore::delete_map(std::string_view building) {
  std::lock_guard lock(mutex_);
  const std::int64_t now_ns = now_unix_ns();
  Expected<Transaction> tx = Transaction::begin(db_, Transaction::Mode::kImmediate);
  if (!tx.ok()) return at(path_, tx.error());
  Expected<CurrentVersion> current = current_version(db_, building);
  if (!current.ok()) return current.error().code == ErrorCode::kNotFound ? current.error() : at(path_, current.error());
  if (Status s = retire_current(db_, current->building_id, now_ns); !s.ok()) return at(path_, s.error());
  Expected<Statement> clear = Statement::prepare(db_, "UPDATE buildings SET current_version = NULL WHERE id = ?1");
  if (!clear.ok()) return at(path_, clear.error());
  if (Status s = clear->bind_all(current->building_id); !s.ok()) return at(path_, s.error());
  if (Status s = clear->run(); !s.ok()) return at(path_, s.error());
  if (Status s = bump_change_counter(db_); !s.ok()) return at(path_, s.error());
  if (Status s = tx->commit(); !s.ok()) return at(path_, s.error());
  return Status::Ok();
}

Expected<std::uint64_t> MapStore::map_version(std::string_view building) {
  std::lock_guard lock(mutex_);
  Expected<Statement> select =
      Statement::prepare(db_, "SELECT current_version FROM buildings WHERE name = ?1 AND current_version IS NOT NULL");
  if (!select.ok()) return at(path_, select.error());
  if (Status s = select->bind(1, building); !s.ok()) return at(path_, s.error());
  Expected<StepResult> row = select->step();
  if (!row.ok()) return at(path_, row.error());
  if (*row != StepResult::kRow) return not_found(building);
  return static_cast<std::uint64_t>(select->column_int64(0));
}

Expected<std::uint64_t> MapStore::change_counter() {
  std::lock_guard lock(mutex_);
  Expected<Statement> select = Statement::prepare(db_, "SELECT change_counter FROM store_state WHERE id = 1");
  if (!select.ok()) return at(path_, select.error());
  Expected<StepResult> row = select->step();
  if (!row.ok()) return at(path_, row.error());
  if (*row != StepResult::kRow) return make_error(ErrorCode::kInternal, path_.string() + ": store_state row missing");
  return static_cast<std::uint64_t>(select->column_int64(0));
}

}  // namespace vlp::storage
