#include "storage/schema_migrations.h"

#include <array>
#include <string>

#include "storage/sqlite_statement.h"

namespace vlp::storage {
namespace {

// Versions of a building count up from 1 and never repeat: latest_version
// remembers the highest one issued, also after the map was deleted
// (current_version NULL). LEDs belong to a map version through a foreign
// key, so an LED row can never point at a version that was not recorded.
constexpr std::string_view kInitialSchema = R"sql(
CREATE TABLE buildings (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  current_version INTEGER,
  latest_version INTEGER NOT NULL DEFAULT 0 CHECK (latest_version >= 0),
  CHECK (current_version IS NULL OR current_version BETWEEN 1 AND latest_version)
);
CREATE TABLE map_versions (
  building_id INTEGER NOT NULL REFERENCES buildings(id) ON DELETE CASCADE,
  version INTEGER NOT NULL CHECK (version >= 1),
  led_count INTEGER NOT NULL CHECK (led_count >= 0),
  created_unix_ns INTEGER NOT NULL,
  retired_unix_ns INTEGER,
  PRIMARY KEY (building_id, version)
);
CREATE TABLE leds (
  building_id INTEGER NOT NULL,
  version INTEGER NOT NULL,
  ordinal INTEGER NOT NULL,
  led_id INTEGER NOT NULL CHECK (led_id BETWEEN 0 AND 4294967295),
  frequency_hz REAL NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  z_m REAL NOT NULL,
  diameter_m REAL NOT NULL,
  PRIMARY KEY (building_id, version, led_id),
  UNIQUE (building_id, version, ordinal),
  FOREIGN KEY (building_id, version) REFERENCES map_versions(building_id, version) ON DELETE CASCADE
) WITHOUT ROWID;
)sql";

// A single counter every map write bumps in its transaction: the server's
// hot reload polls it (one row) instead of comparing every building.
// PRAGMA data_version would not do: it ignores the polling connection's own
// commits, and the server writes uploads through the same store it polls.
constexpr std::string_view kChangeCounter = R"sql(
CREATE TABLE store_state (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  change_counter INTEGER NOT NULL CHECK (change_counter >= 0)
);
INSERT INTO store_state (id, change_counter) VALUES (1, 0);
)sql";

// What each robot's localizer learnt about the robot (core/robot_localizer.h
// RobotLearning: the mount calibration's information matrix and vector, the
// yaw sensor's bias), so that a reconnect or a server restart continues from
// it. Not tied to a map version: it describes the robot, not the building.
constexpr std::string_view kRobotLearning = R"sql(
CREATE TABLE robot_learning (
  building TEXT NOT NULL,
  robot_id TEXT NOT NULL,
  info_00 REAL NOT NULL, info_01 REAL NOT NULL, info_02 REAL NOT NULL,
  info_11 REAL NOT NULL, info_12 REAL NOT NULL, info_22 REAL NOT NULL,
  vector_0 REAL NOT NULL, vector_1 REAL NOT NULL, vector_2 REAL NOT NULL,
  mount_fixes INTEGER NOT NULL CHECK (mount_fixes >= 0),
  yaw_bias_rad REAL NOT NULL,
  yaw_bias_fixes INTEGER NOT NULL CHECK (yaw_bias_fixes >= 0),
  updated_unix_ns INTEGER NOT NULL,
  PRIMARY KEY (building, robot_id)
) WITHOUT ROWID;
)sql";

// Surveys in progress, checkpointed as they arrive (server/survey_
// checkpointer.h): who started each one with which camera and mount, its SLAM
// poses and its frames' decoded lights, so that a crash or an upgrade costs
// at most the input since the last flush. Rows hang off their survey by
// foreign keys with ON DELETE CASCADE: dropping a survey drops all of it in
// one statement. One survey per building, as the server holds them.
constexpr std::string_view kSurveyCheckpoints = R"sql(
CREATE TABLE surveys (
  id INTEGER PRIMARY KEY CHECK (id >= 1),
  building TEXT NOT NULL UNIQUE,
  robot_id TEXT NOT NULL,
  owner_key TEXT NOT NULL,
  width_px INTEGER NOT NULL, height_px INTEGER NOT NULL,
  fx_px REAL NOT NULL, fy_px REAL NOT NULL, cx_px REAL NOT NULL, cy_px REAL NOT NULL,
  k1 REAL NOT NULL, k2 REAL NOT NULL, p1 REAL NOT NULL, p2 REAL NOT NULL, k3 REAL NOT NULL,
  line_time_s REAL NOT NULL, exposure_s REAL NOT NULL,
  r00 REAL NOT NULL, r01 REAL NOT NULL, r02 REAL NOT NULL,
  r10 REAL NOT NULL, r11 REAL NOT NULL, r12 REAL NOT NULL,
  r20 REAL NOT NULL, r21 REAL NOT NULL, r22 REAL NOT NULL,
  tx_m REAL NOT NULL, ty_m REAL NOT NULL, tz_m REAL NOT NULL,
  started_unix_ns INTEGER NOT NULL,
  last_input_unix_ns INTEGER NOT NULL
);
CREATE TABLE survey_poses (
  survey_id INTEGER NOT NULL REFERENCES surveys(id) ON DELETE CASCADE,
  t_ns INTEGER NOT NULL,
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL, yaw_rad REAL NOT NULL,
  PRIMARY KEY (survey_id, t_ns)
) WITHOUT ROWID;
CREATE TABLE survey_frames (
  survey_id INTEGER NOT NULL REFERENCES surveys(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL CHECK (seq >= 0),
  t_ns INTEGER NOT NULL,
  lights INTEGER NOT NULL CHECK (lights >= 0),
  PRIMARY KEY (survey_id, seq)
) WITHOUT ROWID;
CREATE TABLE survey_lights (
  survey_id INTEGER NOT NULL,
  frame_seq INTEGER NOT NULL,
  light INTEGER NOT NULL CHECK (light >= 0),
  exposure_t_ns INTEGER NOT NULL,
  kind INTEGER NOT NULL CHECK (kind BETWEEN 0 AND 3),
  u_px REAL NOT NULL, v_px REAL NOT NULL, diameter_px REAL NOT NULL,
  centre_sigma_px REAL NOT NULL, diameter_sigma_px REAL NOT NULL,
  period_rows REAL NOT NULL, frequency_hz REAL NOT NULL, frequency_sigma_hz REAL NOT NULL,
  confidence REAL NOT NULL,
  PRIMARY KEY (survey_id, frame_seq, light),
  FOREIGN KEY (survey_id, frame_seq) REFERENCES survey_frames(survey_id, seq) ON DELETE CASCADE
) WITHOUT ROWID;
)sql";

// Robot and admin credentials (auth/roles.h, storage/credential_rows.cpp):
// the salted hash of each secret, never the secret. Rows are never deleted,
// so a revoked name stays taken and the count of revoked rows only grows
// (the server polls it to end the sessions of credentials revoked by
// another process). The CHECKs keep a hand-written row from holding what
// the server could not read back; the hash covers key id, role and
// building, so an edited row no longer verifies (auth/credential_hash.h).
constexpr std::string_view kCredentials = R"sql(
CREATE TABLE credentials (
  key_id TEXT PRIMARY KEY CHECK (length(key_id) = 16),
  name TEXT NOT NULL UNIQUE CHECK (length(name) BETWEEN 1 AND 64),
  role TEXT NOT NULL CHECK (role IN ('robot', 'surveyor', 'read-only', 'map-writer', 'server-admin')),
  building TEXT NOT NULL DEFAULT '',
  salt_hex TEXT NOT NULL CHECK (length(salt_hex) = 32),
  hash_hex TEXT NOT NULL CHECK (length(hash_hex) = 64),
  created_unix_ns INTEGER NOT NULL,
  revoked_unix_ns INTEGER
) WITHOUT ROWID;
)sql";

constexpr std::array<Migration, 5> kMigrations{{
    {1, "buildings, map versions and LEDs", kInitialSchema},
    {2, "change counter for hot reload", kChangeCounter},
    {3, "what each robot's localizer learnt about it", kRobotLearning},
    {4, "checkpoints of the surveys in progress", kSurveyCheckpoints},
    {5, "robot and admin credentials, hashed", kCredentials},
}};

Expected<int> read_version(sqlite3* db) {
  Expected<Statement> select = Statement::prepare(db, "SELECT version FROM schema_version WHERE id = 1");
  if (!select.ok()) return select.error();
  Expected<Statement::StepResult> row = select->step();
  if (!row.ok()) return row.error();
  if (*row != Statement::StepResult::kRow) return 0;
  return static_cast<int>(select->column_int64(0));
}

}  // namespace

std::span<const Migration> migrations() { return kMigrations; }

int latest_schema_version() { return kMigrations.back().version; }

Expected<int> migrate(sqlite3* db) {
  // The version table itself is created outside the steps: it is how a step
  // is known to have run. IF NOT EXISTS makes a concurrent open harmless.
  if (Status s = exec(db,
                      "CREATE TABLE IF NOT EXISTS schema_version ("
                      " id INTEGER PRIMARY KEY CHECK (id = 1), version INTEGER NOT NULL)",
                      "creating schema_version");
      !s.ok()) {
    return s.error();
  }
  for (const Migration& step : kMigrations) {
    // IMMEDIATE: two processes opening a fresh file at once serialise here,
    // and the second sees the first one's version and skips the step.
    Expected<Transaction> tx = Transaction::begin(db, Transaction::Mode::kImmediate);
    if (!tx.ok()) return tx.error();
    Expected<int> current = read_version(db);
    if (!current.ok()) return current.error();
    if (*current > latest_schema_version()) {
      return make_error(ErrorCode::kInvalidArgument,
                        "database schema version " + std::to_string(*current) +
                            " is newer than this build knows (up to " + std::to_string(latest_schema_version()) +
                            "); use a newer vlp");
    }
    if (*current >= step.version) continue;  // the transaction rolls back: nothing was written
    if (*current != step.version - 1) {
      return make_error(ErrorCode::kInternal, "schema at version " + std::to_string(*current) +
                                                  " cannot take step " + std::to_string(step.version));
    }
    const std::string what = "schema migration " + std::to_string(step.version) + " (" +
                             std::string(step.description) + ")";
    if (Status s = exec(db, step.sql, what); !s.ok()) return s.error();
    Expected<Statement> record = Statement::prepare(
        db, "INSERT INTO schema_version (id, version) VALUES (1, ?1) ON CONFLICT(id) DO UPDATE SET version = ?1");
    if (!record.ok()) return record.error();
    if (Status s = record->bind(1, static_cast<std::int64_t>(step.version)); !s.ok()) return s.error();
    if (Status s = record->run(); !s.ok()) return s.error();
    if (Status s = tx->commit(); !s.ok()) return s.error();
  }
  // A file already at the newest version took no step; report what it has.
  return read_version(db);
}

}  // namespace vlp::storage
