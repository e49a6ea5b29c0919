// The store's robot_learning table: what a robot's localizer learnt survives
// the store being closed and opened again, replaces the robot's previous row,
// and a row that is not a valid learning is refused on the way in and out.
#include <sqlite3.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "storage/map_store.h"
#include "tests/storage/temp_dir.h"

namespace vlp::storage {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

RobotLearning learning(double scale) {
  RobotLearning l;
  l.mount.information << 4e6 * scale, 1e5, -2e3, 1e5, 3e6, 5e2, -2e3, 5e2, 7e5;
  l.mount.information_vector = Eigen::Vector3d(-1200.0, 850.0, 3.5) * scale;
  l.mount.fixes_used = 306;
  l.yaw_bias_rad = 0.0123;
  l.yaw_bias_fixes = 17;
  return l;
}

std::unique_ptr<MapStore> open(const std::filesystem::path& path) {
  auto store = MapStore::open(path);
  EXPECT_TRUE(store.ok()) << store.error().message;
  return store.ok() ? std::move(*store) : nullptr;
}

TEST(RobotLearningTable, RoundTripsAcrossAReopenAndReplacesTheRobotsRow) {
  TempDir dir;
  {
    auto store = open(dir / "maps.db");
    ASSERT_TRUE(store);
    auto none = store->get_robot_learning("lab-a", "r1");
    ASSERT_TRUE(none.ok()) << none.error().message;
    EXPECT_FALSE(none->has_value());
    ASSERT_TRUE(store->put_robot_learning("lab-a", "r1", learning(1.0)));
    ASSERT_TRUE(store->put_robot_learning("lab-a", "r1", learning(2.0)));  // the robot learnt more
    ASSERT_TRUE(store->put_robot_learning("lab-a", "r2", learning(1.0)));
  }
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  auto got = store->get_robot_learning("lab-a", "r1");
  ASSERT_TRUE(got.ok()) << got.error().message;
  ASSERT_TRUE(got->has_value());
  const RobotLearning want = learning(2.0);
  EXPECT_EQ((*got)->mount.information, want.mount.information);
  EXPECT_EQ((*got)->mount.information_vector, want.mount.information_vector);
  EXPECT_EQ((*got)->mount.fixes_used, 306);
  EXPECT_EQ((*got)->yaw_bias_rad, 0.0123);
  EXPECT_EQ((*got)->yaw_bias_fixes, 17);
  auto other_building = store->get_robot_learning("lab-b", "r1");
  ASSERT_TRUE(other_building.ok());
  EXPECT_FALSE(other_building->has_value());
}

TEST(RobotLearningTable, RefusesNamesAndLearningsOutOfBounds) {
  TempDir dir;
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  Status bad_id = store->put_robot_learning("lab-a", std::string(kMaxRobotIdBytes + 1, 'r'), learning(1.0));
  ASSERT_FALSE(bad_id.ok());
  EXPECT_EQ(bad_id.error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(store->put_robot_learning("", "r1", learning(1.0)).ok());
  RobotLearning not_psd = learning(1.0);
  not_psd.mount.information(0, 0) = -5.0;
  Status refused = store->put_robot_learning("lab-a", "r1", not_psd);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.error().message, HasSubstr("positive semi-definite"));
  auto nothing = store->get_robot_learning("lab-a", "r1");
  ASSERT_TRUE(nothing.ok());
  EXPECT_FALSE(nothing->has_value()) << "a refused learning writes nothing";
}

TEST(RobotLearningTable, ARowThatIsNoValidLearningIsRefusedOnRead) {
  TempDir dir;
  {
    auto store = open(dir / "maps.db");
    ASSERT_TRUE(store);
    ASSERT_TRUE(store->put_robot_learning("lab-a", "r1", learning(1.0)));
  }
  // Someone edits the file by hand.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "maps.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE robot_learning SET yaw_bias_rad = 9.0", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  auto store = open(dir / "maps.db");
  ASSERT_TRUE(store);
  auto got = store->get_robot_learning("lab-a", "r1");
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(got.error().message, HasSubstr("'r1'"));
}

}  // namespace
}  // namespace vlp::storage
