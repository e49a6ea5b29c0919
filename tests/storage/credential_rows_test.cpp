// The store's credentials table: rows survive a reopen, names and key ids
// are unique (also after a revoke), a revoked row keeps its history, bad
// rows are refused on the way in, and a row damaged in the file is refused
// on the way out. A row whose role or building was edited still reads
// back (the CHECKs allow it) but no longer verifies against its hash.
#include <sqlite3.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auth/credential_hash.h"
#include "storage/map_store.h"
#include "tests/storage/temp_dir.h"

namespace vlp::storage {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

std::unique_ptr<MapStore> open(const std::filesystem::path& path, std::int64_t* clock = nullptr) {
  MapStoreOptions options;
  if (clock) options.now_unix_ns = [clock] { return *clock; };
  auto store = MapStore::open(path, options);
  EXPECT_TRUE(store.ok()) << store.error().message;
  return store.ok() ? std::move(*store) : nullptr;
}

struct Made {
  CredentialRow row;
  std::string secret;
};

Made made(const std::string& name, auth::Role role, const std::string& building) {
  Expected<auth::NewCredential> c = auth::make_credential(role, building);
  EXPECT_TRUE(c.ok());
  CredentialRow row;
  row.key_id = c->token.key_id;
  row.name = name;
  row.role = auth::to_string(role);
  row.building = building;
  row.salt_hex = c->salt_hex;
  row.hash_hex = c->hash_hex;
  return {row, c->token.secret};
}

bool verifies(const CredentialRow& row, const std::string& secret) {
  Expected<auth::Role> role = auth::parse_role(row.role);
  if (!role) return false;
  return auth::verify_credential({row.key_id, *role, row.building}, row.salt_hex, row.hash_hex, secret);
}

void exec(const std::filesystem::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

TEST(CredentialTable, RowsRoundTripAcrossAReopenOrderedByName) {
  TempDir dir;
  std::int64_t now = 1'700'000'000'000'000'000;
  const Made robot = made("lab-a-robots", auth::Role::kRobot, "lab-a");
  const Made admin = made("alice", auth::Role::kServerAdmin, "");
  {
    auto store = open(dir / "maps.db", &now);
    ASSERT_TRUE(store);
    Expected<CredentialRow> added = store->add_credential(robot.row);
    ASSERT_TRUE(added.ok()) << added.error().message;
    EXPECT_EQ(added->created_unix_ns, now);
    EXPECT_EQ(added->revoked_unix_ns, 0);
    ASSERT_TRUE(store->add_credential(admin.row).ok());
  }
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  auto found = store->find_credential(robot.row.key_id);
  ASSERT_TRUE(found.ok()) << found.error().message;
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ((*found)->name, "lab-a-robots");
  EXPECT_EQ((*found)->role, "robot");
  EXPECT_EQ((*found)->building, "lab-a");
  EXPECT_EQ((*found)->created_unix_ns, now);
  EXPECT_TRUE(verifies(**found, robot.secret));
  auto listed = store->list_credentials();
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 2u);
  EXPECT_EQ((*listed)[0].name, "alice");
  EXPECT_EQ((*listed)[1].name, "lab-a-robots");
  auto missing = store->find_credential("0000000000000000");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(missing->has_value());
  auto malformed = store->find_credential("not-a-key");
  ASSERT_TRUE(malformed.ok());
  EXPECT_FALSE(malformed->has_value());
}

TEST(CredentialTable, ARevokedCredentialKeepsItsRowAndItsName) {
  TempDir dir;
  std::int64_t now = 1000;
  auto store = open(dir / "maps.db", &now);
  ASSERT_TRUE(store);
  const Made robot = made("lab-a-robots", auth::Role::kRobot, "lab-a");
  ASSERT_TRUE(store->add_credential(robot.row).ok());
  auto count = store->revoked_credential_count();
  ASSERT_TRUE(count.ok());
  EXPECT_EQ(*count, 0u);

  now = 2000;
  Expected<CredentialRow> revoked = store->revoke_credential("lab-a-robots");
  ASSERT_TRUE(revoked.ok()) << revoked.error().message;
  EXPECT_EQ(revoked->revoked_unix_ns, 2000);
  EXPECT_EQ(revoked->created_unix_ns, 1000);
  now = 3000;  // revoking again changes nothing
  revoked = store->revoke_credential("lab-a-robots");
  ASSERT_TRUE(revoked.ok());
  EXPECT_EQ(revoked->revoked_unix_ns, 2000);
  EXPECT_EQ(*store->revoked_credential_count(), 1u);
  auto keys = store->revoked_credential_keys();
  ASSERT_TRUE(keys.ok());
  EXPECT_THAT(*keys, ::testing::ElementsAre(robot.row.key_id));

  auto found = store->find_credential(robot.row.key_id);
  ASSERT_TRUE(found.ok() && found->has_value());
  EXPECT_EQ((*found)->revoked_unix_ns, 2000);

  // The name stays taken, so a listing never shows two credentials of one name.
  Expected<CredentialRow> again = store->add_credential(made("lab-a-robots", auth::Role::kRobot, "lab-a").row);
  ASSERT_FALSE(again.ok());
  EXPECT_THAT(again.error().message, HasSubstr("revoked"));
  Expected<CredentialRow> nobody = store->revoke_credential("nobody");
  ASSERT_FALSE(nobody.ok());
  EXPECT_EQ(nobody.error().code, ErrorCode::kNotFound);
}

TEST(CredentialTable, RefusesRowsThatBreakTheirChecks) {
  TempDir dir;
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  const auto refused = [&](CredentialRow row, const std::string& why) {
    Expected<CredentialRow> r = store->add_credential(row);
    EXPECT_FALSE(r.ok()) << why;
    if (!r.ok()) {
      EXPECT_THAT(r.error().message, HasSubstr(why));
    }
  };
  const CredentialRow good = made("good", auth::Role::kRobot, "lab-a").row;
  CredentialRow r = good;
  r.name = "has space";
  refused(r, "character");
  r = good;
  r.name = std::string(kMaxCredentialNameBytes + 1, 'n');
  refused(r, "outside 1..");
  r = good;
  r.role = "root";
  refused(r, "not one of");
  r = good;
  r.building = "";
  refused(r, "needs a building");
  r = made("admin", auth::Role::kServerAdmin, "").row;
  r.building = "lab-a";
  refused(r, "takes none");
  r = good;
  r.key_id = "0123";
  refused(r, "key id");
  r = good;
  r.hash_hex = "zz";
  refused(r, "hash");
  r = good;
  r.salt_hex = std::string(32, 'G');
  refused(r, "salt");
  ASSERT_TRUE(store->add_credential(good).ok());
  r = made("other-name", auth::Role::kRobot, "lab-a").row;
  r.key_id = good.key_id;
  refused(r, "key id");
  EXPECT_EQ(store->list_credentials()->size(), 1u);
}

TEST(CredentialTable, ATamperedRowNoLongerVerifiesOrIsRefused) {
  TempDir dir;
  const auto path = dir / "maps.db";
  const Made robot = made("lab-a-robots", auth::Role::kRobot, "lab-a");
  const Made other = made("lab-b-robots", auth::Role::kRobot, "lab-b");
  {
    auto store = open(path);
    ASSERT_TRUE(store);
    ASSERT_TRUE(store->add_credential(robot.row).ok());
    ASSERT_TRUE(store->add_credential(other.row).ok());
  }
  // Someone with write access to the file makes the robot credential a
  // server admin, and moves the other to a building it was not made for.
  exec(path, "UPDATE credentials SET role = 'server-admin', building = '' WHERE name = 'lab-a-robots'");
  exec(path, "UPDATE credentials SET building = 'lab-a' WHERE name = 'lab-b-robots'");
  {
    auto store = open(path);
    ASSERT_TRUE(store);
    auto elevated = store->find_credential(robot.row.key_id);
    ASSERT_TRUE(elevated.ok() && elevated->has_value());
    EXPECT_EQ((*elevated)->role, "server-admin");
    EXPECT_FALSE(verifies(**elevated, robot.secret)) << "an edited role must not verify";
    auto moved = store->find_credential(other.row.key_id);
    ASSERT_TRUE(moved.ok() && moved->has_value());
    EXPECT_FALSE(verifies(**moved, other.secret)) << "an edited building must not verify";
  }
  // A row the server could not have written: read back as an error naming it.
  exec(path, "UPDATE credentials SET role = 'robot', building = '' WHERE name = 'lab-a-robots'");
  auto store = open(path);
  ASSERT_TRUE(store);
  auto damaged = store->find_credential(robot.row.key_id);
  ASSERT_FALSE(damaged.ok());
  EXPECT_EQ(damaged.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(damaged.error().message, HasSubstr(robot.row.key_id));
  EXPECT_THAT(damaged.error().message, HasSubstr("damaged"));
  EXPECT_FALSE(store->list_credentials().ok());
}

TEST(CredentialTable, TheSchemaRefusesRowsTheCodeCouldNotRead) {
  TempDir dir;
  const auto path = dir / "maps.db";
  ASSERT_TRUE(open(path));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::string insert =
      "INSERT INTO credentials (key_id, name, role, building, salt_hex, hash_hex, created_unix_ns) VALUES "
      "('0123456789abcdef', 'x', 'root', '', '" +
      std::string(32, '0') + "', '" + std::string(64, '0') + "', 1)";
  EXPECT_NE(sqlite3_exec(db, insert.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << "unknown role accepted";
  sqlite3_close(db);
}

}  // namespace
}  // namespace vlp::storage
