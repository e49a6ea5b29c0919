// Schema migrations, re-opening, and files that are not (or no longer)
// good databases.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "storage/map_store.h"
#include "storage/schema_migrations.h"
#include "tests/storage/temp_dir.h"
#include "tests/storage/test_maps.h"

namespace vlp::storage {
namespace {

using ::testing::AnyOf;
using ::testing::HasSubstr;
using testing::grid_map;
using testing::TempDir;

// Raw SQL on a file, bypassing the store, to set up old or odd schemas.
void run_sql(const std::filesystem::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  EXPECT_EQ(rc, SQLITE_OK) << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

std::int64_t query_int(const std::filesystem::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::int64_t value = -1;
  if (sqlite3_step(stmt) == SQLITE_ROW) value = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return value;
}

TEST(Migrations, AreNumberedOneByOne) {
  int expected = 1;
  for (const Migration& m : migrations()) {
    EXPECT_EQ(m.version, expected++);
    EXPECT_FALSE(m.sql.empty());
  }
  EXPECT_EQ(latest_schema_version(), expected - 1);
}

TEST(Migrations, EmptyFileGetsTheWholeSchema) {
  TempDir dir;
  const auto path = dir / "maps.db";
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ((*store)->schema_version(), latest_schema_version());
  store.value().reset();
  EXPECT_EQ(query_int(path, "SELECT version FROM schema_version"), latest_schema_version());
  for (const char* table : {"buildings", "map_versions", "leds", "store_state"}) {
    EXPECT_EQ(query_int(path, std::string("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = '") +
                                  table + "'"),
              1)
        << table;
  }
  EXPECT_EQ(query_int(path, "SELECT change_counter FROM store_state"), 0);
}

TEST(Migrations, ReopeningRunsNoStepTwice) {
  TempDir dir;
  const auto path = dir / "maps.db";
  {
    Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->put_map(grid_map("lab-a", 3)).ok());
  }
  for (int i = 0; i < 3; ++i) {
    Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    EXPECT_EQ((*store)->schema_version(), latest_schema_version());
    // Step 2 inserts the counter row: run again it would fail or reset it.
    EXPECT_EQ(*(*store)->change_counter(), 1u);
    EXPECT_EQ(*(*store)->map_version("lab-a"), 1u);
  }
}

TEST(Migrations, AnOldFileIsUpgradedKeepingItsMaps) {
  TempDir dir;
  const auto path = dir / "maps.db";
  // A file as the first release left it: step 1 only, with one map.
  run_sql(path, "CREATE TABLE schema_version (id INTEGER PRIMARY KEY CHECK (id = 1), version INTEGER NOT NULL);" +
                    std::string(migrations()[0].sql) +
                    "INSERT INTO schema_version VALUES (1, 1);"
                    "INSERT INTO buildings (id, name, current_version, latest_version) VALUES (1, 'old', 1, 1);"
                    "INSERT INTO map_versions VALUES (1, 1, 1, 123, NULL);"
                    "INSERT INTO leds VALUES (1, 1, 0, 5, 1500.0, 1.0, 2.0, 3.0, 0.1);");
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ((*store)->schema_version(), latest_schema_version());
  Expected<VersionedMap> got = (*store)->get_map("old");
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_EQ(got->version, 1u);
  EXPECT_EQ(got->updated_unix_ns, 123);
  ASSERT_EQ(got->map.leds.size(), 1u);
  EXPECT_EQ(got->map.leds[0].id, 5u);
  EXPECT_EQ(got->map.leds[0].position_m, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_TRUE((*store)->change_counter().ok());
}

TEST(Migrations, AFileAtVersion4KeepsItsSurveysAndGainsCredentials) {
  TempDir dir;
  const auto path = dir / "maps.db";
  // A file as the release with survey checkpoints (step 4) left it: a map, a
  // robot's learning and a survey in progress, no credentials table yet.
  std::string steps;
  for (const Migration& m : migrations()) {
    if (m.version <= 4) steps += std::string(m.sql);
  }
  run_sql(path,
          "CREATE TABLE schema_version (id INTEGER PRIMARY KEY CHECK (id = 1), version INTEGER NOT NULL);" + steps +
              "INSERT INTO schema_version VALUES (1, 4);"
              "INSERT INTO buildings (id, name, current_version, latest_version) VALUES (1, 'old', 1, 1);"
              "INSERT INTO map_versions VALUES (1, 1, 1, 123, NULL);"
              "INSERT INTO leds VALUES (1, 1, 0, 5, 1500.0, 1.0, 2.0, 3.0, 0.1);"
              "INSERT INTO robot_learning VALUES ('old', 'r1', 1, 0, 0, 1, 0, 1, 0, 0, 0, 3, 0.01, 4, 456);"
              "INSERT INTO surveys VALUES (1, 'old', 'r1', 'owner', 640, 480, 500, 500, 320, 240,"
              " 0, 0, 0, 0, 0, 3e-5, 1e-4, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0.2, 789, 790);"
              "INSERT INTO survey_poses VALUES (1, 1000, 0.5, 0.5, 0, 0);");
  ASSERT_EQ(query_int(path, "SELECT count(*) FROM sqlite_master WHERE name = 'credentials'"), 0);
  {
    Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    EXPECT_EQ((*store)->schema_version(), 5);
    EXPECT_EQ(latest_schema_version(), 5);
    Expected<VersionedMap> got = (*store)->get_map("old");
    ASSERT_TRUE(got.ok()) << got.error().message;
    EXPECT_EQ(got->map.leds.size(), 1u);
    Expected<std::vector<CredentialRow>> none = (*store)->list_credentials();
    ASSERT_TRUE(none.ok()) << none.error().message;
    EXPECT_TRUE(none->empty());
    CredentialRow row;
    row.key_id = "0123456789abcdef";
    row.name = "robot-1";
    row.role = "robot";
    row.building = "old";
    row.salt_hex = std::string(32, 'a');
    row.hash_hex = std::string(64, 'b');
    Expected<CredentialRow> added = (*store)->add_credential(row);
    ASSERT_TRUE(added.ok()) << added.error().message;
    Expected<LoadedSurveys> surveys = (*store)->load_survey_checkpoints();
    ASSERT_TRUE(surveys.ok()) << surveys.error().message;
    ASSERT_EQ(surveys->surveys.size(), 1u) << (surveys->refused.empty() ? "" : surveys->refused[0]);
  }
  EXPECT_EQ(query_int(path, "SELECT version FROM schema_version"), 5);
  EXPECT_EQ(query_int(path, "SELECT count(*) FROM surveys WHERE building = 'old'"), 1);
  EXPECT_EQ(query_int(path, "SELECT count(*) FROM survey_poses"), 1);
  EXPECT_EQ(query_int(path, "SELECT mount_fixes FROM robot_learning WHERE robot_id = 'r1'"), 3);
  EXPECT_EQ(query_int(path, "SELECT count(*) FROM credentials"), 1);
}

TEST(Migrations, AFileFromANewerBuildIsRefused) {
  TempDir dir;
  const auto path = dir / "maps.db";
  { ASSERT_TRUE(MapStore::open(path).ok()); }
  run_sql(path, "UPDATE schema_version SET version = 99");
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(store.error().message, HasSubstr("schema version 99 is newer"));
  EXPECT_THAT(store.error().message, HasSubstr(path.string()));
}

TEST(Migrations, ForeignKeysAreEnforced) {
  TempDir dir;
  const auto path = dir / "maps.db";
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_TRUE(store.ok());
  // An LED of a version that was never recorded: the store's own
  // connection has foreign_keys on, so the schema itself refuses it.
  ASSERT_TRUE((*store)->put_map(grid_map("lab-a", 2)).ok());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "PRAGMA foreign_keys = ON", nullptr, nullptr, nullptr);
  EXPECT_NE(sqlite3_exec(db, "INSERT INTO leds VALUES (1, 9, 0, 77, 1500, 0, 0, 0, 0.1)", nullptr, nullptr, nullptr),
            SQLITE_OK);
  EXPECT_THAT(sqlite3_errmsg(db), HasSubstr("FOREIGN KEY"));
  sqlite3_close(db);
}

TEST(Migrations, StoreRunsInWalMode) {
  TempDir dir;
  const auto path = dir / "maps.db";
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_TRUE(store.ok());
  EXPECT_TRUE(std::filesystem::exists(path.string() + "-wal"));
}

TEST(BadFiles, NotADatabaseIsAClearIoError) {
  TempDir dir;
  const auto path = dir / "maps.db";
  {
    std::ofstream out(path);
    for (int i = 0; i < 200; ++i) out << "{\"format\": \"vlp-map\", \"this is\": \"json, not SQLite\"}\n";
  }
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.error().code, ErrorCode::kIoError);
  EXPECT_THAT(store.error().message, HasSubstr(path.string()));
  EXPECT_THAT(store.error().message, HasSubstr("not a database"));
}

TEST(BadFiles, CorruptedPagesAreReportedNotServed) {
  TempDir dir;
  const auto path = dir / "maps.db";
  {
    Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->put_map(grid_map("lab-a", 60)).ok());
  }  // the last connection closing checkpoints the WAL into the file
  ASSERT_FALSE(std::filesystem::exists(path.string() + "-wal"));
  const auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 4096u * 2);
  {
    // Scribble over everything after the first page (the header stays, so
    // SQLite still takes it for a database).
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(4096);
    for (std::uintmax_t i = 4096; i < size; ++i) file.put(static_cast<char>((i * 7919) & 0xFF));
  }
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  if (store.ok()) {
    Expected<VersionedMap> got = (*store)->get_map("lab-a");
    ASSERT_FALSE(got.ok()) << "a damaged file served a map";
    EXPECT_THAT(got.error().code, AnyOf(ErrorCode::kIoError, ErrorCode::kInternal));
  } else {
    EXPECT_EQ(store.error().code, ErrorCode::kIoError);
    EXPECT_THAT(store.error().message, HasSubstr(path.string()));
  }
}

TEST(BadFiles, AnEmptyFileIsAFreshDatabase) {
  TempDir dir;
  const auto path = dir / "maps.db";
  { std::ofstream touch(path); }
  Expected<std::unique_ptr<MapStore>> store = MapStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  EXPECT_EQ((*store)->schema_version(), latest_schema_version());
}

}  // namespace
}  // namespace vlp::storage
