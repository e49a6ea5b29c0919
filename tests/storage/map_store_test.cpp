#include "storage/map_store.h"

#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/storage/temp_dir.h"
#include "tests/storage/test_maps.h"

namespace vlp::storage {
namespace {

using ::testing::HasSubstr;
using testing::expect_same_map;
using testing::grid_map;
using testing::TempDir;

class MapStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    MapStoreOptions options;
    options.now_unix_ns = [this] { return clock_ns_ += 1000; };
    Expected<std::unique_ptr<MapStore>> opened = MapStore::open(dir_ / "maps.db", options);
    ASSERT_TRUE(opened.ok()) << opened.error().message;
    store_ = std::move(opened.value());
  }

  TempDir dir_;
  std::int64_t clock_ns_ = 1'700'000'000'000'000'000;
  std::unique_ptr<MapStore> store_;
};

TEST_F(MapStoreTest, PutThenGetRoundTripsEveryField) {
  const LedMap map = grid_map("lab-a", 25, 0.5);
  Expected<MapSummary> put = store_->put_map(map);
  ASSERT_TRUE(put.ok()) << put.error().message;
  EXPECT_EQ(put->building, "lab-a");
  EXPECT_EQ(put->version, 1u);
  EXPECT_EQ(put->led_count, 25u);
  EXPECT_EQ(put->updated_unix_ns, clock_ns_);

  Expected<VersionedMap> got = store_->get_map("lab-a");
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_EQ(got->version, 1u);
  EXPECT_EQ(got->updated_unix_ns, put->updated_unix_ns);
  expect_same_map(got->map, map);
}

TEST_F(MapStoreTest, KeepsUploadOrderNotIdOrder) {
  LedMap map = grid_map("lab-a", 5);
  std::swap(map.leds[0], map.leds[4]);
  ASSERT_TRUE(store_->put_map(map).ok());
  Expected<VersionedMap> got = store_->get_map("lab-a");
  ASSERT_TRUE(got.ok());
  expect_same_map(got->map, map);
}

TEST_F(MapStoreTest, EachUploadBumpsTheVersionAndReplacesTheLeds) {
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 10)).ok());
  const LedMap second = grid_map("lab-a", 4, 1.0);
  Expected<MapSummary> put = store_->put_map(second);
  ASSERT_TRUE(put.ok());
  EXPECT_EQ(put->version, 2u);

  Expected<VersionedMap> got = store_->get_map("lab-a");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->version, 2u);
  expect_same_map(got->map, second);  // none of the first map's 10 LEDs left over

  Expected<std::uint64_t> version = store_->map_version("lab-a");
  ASSERT_TRUE(version.ok());
  EXPECT_EQ(*version, 2u);
}

TEST_F(MapStoreTest, VersionsArePerBuilding) {
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 3)).ok());
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 3)).ok());
  Expected<MapSummary> b = store_->put_map(grid_map("lab-b", 3));
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->version, 1u);
  EXPECT_EQ(*store_->map_version("lab-a"), 2u);
}

TEST_F(MapStoreTest, HistoryKeepsOldVersionsMetadata) {
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 10)).ok());
  const std::int64_t first_ns = clock_ns_;
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 4)).ok());
  const std::int64_t second_ns = clock_ns_;
  Expected<std::vector<MapVersionRecord>> history = store_->map_history("lab-a");
  ASSERT_TRUE(history.ok()) << history.error().message;
  ASSERT_EQ(history->size(), 2u);
  EXPECT_EQ((*history)[0].version, 1u);
  EXPECT_EQ((*history)[0].led_count, 10u);
  EXPECT_EQ((*history)[0].created_unix_ns, first_ns);
  EXPECT_EQ((*history)[0].retired_unix_ns, second_ns);
  EXPECT_EQ((*history)[1].version, 2u);
  EXPECT_EQ((*history)[1].retired_unix_ns, 0);
}

TEST_F(MapStoreTest, UnknownBuildingIsNotFound) {
  Expected<VersionedMap> got = store_->get_map("nowhere");
  ASSERT_FALSE(got.ok());
  EXPECT_EQ(got.error().code, ErrorCode::kNotFound);
  EXPECT_THAT(got.error().message, HasSubstr("'nowhere'"));
  EXPECT_EQ(store_->map_version("nowhere").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(store_->delete_map("nowhere").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(store_->map_history("nowhere").error().code, ErrorCode::kNotFound);
}

TEST_F(MapStoreTest, InvalidMapsAreRefusedAndNothingIsWritten) {
  const LedMap good = grid_map("lab-a", 5);
  ASSERT_TRUE(store_->put_map(good).ok());
  const std::uint64_t changes = *store_->change_counter();

  LedMap duplicate = grid_map("lab-a", 5, 2.0);
  duplicate.leds[3].id = duplicate.leds[1].id;
  Expected<MapSummary> put = store_->put_map(duplicate);
  ASSERT_FALSE(put.ok());
  EXPECT_EQ(put.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(put.error().message, HasSubstr(std::to_string(duplicate.leds[1].id)));

  LedMap clash = grid_map("lab-a", 5, 2.0);
  clash.leds[1].frequency_hz = clash.leds[0].frequency_hz + 1.0;  // 2 m apart, 1 Hz apart
  put = store_->put_map(clash);
  ASSERT_FALSE(put.ok());
  EXPECT_EQ(put.error().code, ErrorCode::kInvalidArgument);
  EXPECT_THAT(put.error().message, HasSubstr(std::to_string(clash.leds[0].id)));

  LedMap not_finite = grid_map("lab-a", 5, 2.0);
  not_finite.leds[2].position_m.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(store_->put_map(not_finite).ok());

  LedMap empty = grid_map("lab-a", 0);
  EXPECT_FALSE(store_->put_map(empty).ok());

  Expected<VersionedMap> got = store_->get_map("lab-a");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->version, 1u);
  expect_same_map(got->map, good);
  EXPECT_EQ(*store_->change_counter(), changes);
  EXPECT_EQ(store_->map_history("lab-a")->size(), 1u);
}

TEST_F(MapStoreTest, ValidationOptionsArePassedThrough) {
  LedMap close = grid_map("lab-a", 2);
  close.leds[1].frequency_hz = close.leds[0].frequency_hz + 10.0;
  EXPECT_FALSE(store_->put_map(close).ok());
  MapValidationOptions loose;
  loose.min_frequency_separation_hz = 5.0;
  EXPECT_TRUE(store_->put_map(close, loose).ok());
}

TEST_F(MapStoreTest, BadBuildingNamesAreRefused) {
  EXPECT_EQ(store_->put_map(grid_map("", 2)).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(store_->put_map(grid_map(std::string(kMaxBuildingNameBytes + 1, 'a'), 2)).error().code,
            ErrorCode::kLimitExceeded);
  Expected<MapSummary> control = store_->put_map(grid_map("lab\na", 2));
  ASSERT_FALSE(control.ok());
  EXPECT_THAT(control.error().message, HasSubstr("control character 10 at byte 3"));
  EXPECT_TRUE(store_->put_map(grid_map(std::string(kMaxBuildingNameBytes, 'a'), 2)).ok());
  EXPECT_TRUE(store_->put_map(grid_map("Gebäude 7 / Halle 'B'; DROP TABLE leds", 2)).ok());
  EXPECT_TRUE(store_->get_map("Gebäude 7 / Halle 'B'; DROP TABLE leds").ok());
}

TEST_F(MapStoreTest, ListIsOrderedByNameAndSkipsDeletedMaps) {
  ASSERT_TRUE(store_->put_map(grid_map("zeta", 2)).ok());
  ASSERT_TRUE(store_->put_map(grid_map("alpha", 3)).ok());
  ASSERT_TRUE(store_->put_map(grid_map("alpha", 4)).ok());
  ASSERT_TRUE(store_->put_map(grid_map("mid", 1)).ok());
  ASSERT_TRUE(store_->delete_map("mid").ok());
  Expected<std::vector<MapSummary>> list = store_->list_maps();
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[0].building, "alpha");
  EXPECT_EQ((*list)[0].version, 2u);
  EXPECT_EQ((*list)[0].led_count, 4u);
  EXPECT_EQ((*list)[1].building, "zeta");
}

TEST_F(MapStoreTest, DeleteThenReuploadNeverReusesAVersion) {
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 2)).ok());
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 2)).ok());
  ASSERT_TRUE(store_->delete_map("lab-a").ok());
  EXPECT_EQ(store_->get_map("lab-a").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(store_->delete_map("lab-a").error().code, ErrorCode::kNotFound);
  Expected<MapSummary> again = store_->put_map(grid_map("lab-a", 2));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->version, 3u);
  Expected<std::vector<MapVersionRecord>> history = store_->map_history("lab-a");
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history->size(), 3u);
  EXPECT_NE((*history)[1].retired_unix_ns, 0);  // retired by the delete
}

TEST_F(MapStoreTest, ChangeCounterMovesOnEveryWriteOnly) {
  const std::uint64_t start = *store_->change_counter();
  EXPECT_EQ(*store_->change_counter(), start);
  ASSERT_TRUE(store_->put_map(grid_map("lab-a", 2)).ok());
  const std::uint64_t after_put = *store_->change_counter();
  EXPECT_GT(after_put, start);
  ASSERT_TRUE(store_->get_map("lab-a").ok());
  ASSERT_TRUE(store_->list_maps().ok());
  EXPECT_EQ(*store_->change_counter(), after_put);
  ASSERT_TRUE(store_->delete_map("lab-a").ok());
  EXPECT_GT(*store_->change_counter(), after_put);
}

TEST_F(MapStoreTest, ChangeCounterSeesCommitsOfAnotherConnection) {
  Expected<std::unique_ptr<MapStore>> other = MapStore::open(store_->path());
  ASSERT_TRUE(other.ok()) << other.error().message;
  const std::uint64_t before = *store_->change_counter();
  ASSERT_TRUE((*other)->put_map(grid_map("lab-a", 3)).ok());
  EXPECT_GT(*store_->change_counter(), before);
  Expected<VersionedMap> got = store_->get_map("lab-a");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->map.leds.size(), 3u);
}

TEST_F(MapStoreTest, DataSurvivesReopening) {
  const LedMap map = grid_map("lab-a", 7, 0.25);
  ASSERT_TRUE(store_->put_map(map).ok());
  const std::filesystem::path path = store_->path();
  store_.reset();
  Expected<std::unique_ptr<MapStore>> reopened = MapStore::open(path);
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  Expected<VersionedMap> got = (*reopened)->get_map("lab-a");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->version, 1u);
  expect_same_map(got->map, map);
}

TEST_F(MapStoreTest, ConcurrentCallersFromManyThreads) {
  // Writers on two buildings and readers on both; the store's mutex
  // serialises them, so every version is seen whole and counts up by one.
  constexpr int kUploadsPerWriter = 20;
  std::vector<std::thread> threads;
  for (const char* building : {"a", "b"}) {
    threads.emplace_back([this, building] {
      for (int i = 0; i < kUploadsPerWriter; ++i) {
        Expected<MapSummary> put = store_->put_map(grid_map(building, 1 + i % 7, i));
        ASSERT_TRUE(put.ok()) << put.error().message;
        EXPECT_EQ(put->version, static_cast<std::uint64_t>(i + 1));
      }
    });
  }
  for (int r = 0; r < 2; ++r) {
    threads.emplace_back([this] {
      for (int i = 0; i < 50; ++i) {
        Expected<VersionedMap> got = store_->get_map(i % 2 ? "a" : "b");
        if (!got.ok()) {
          EXPECT_EQ(got.error().code, ErrorCode::kNotFound);  // before the first upload
          continue;
        }
        const int upload = static_cast<int>(got->version) - 1;
        EXPECT_EQ(got->map.leds.size(), static_cast<std::size_t>(1 + upload % 7));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(*store_->map_version("a"), static_cast<std::uint64_t>(kUploadsPerWriter));
}

TEST(MapStoreOpen, MissingFolderGivesAClearError) {
  TempDir dir;
  Expected<std::unique_ptr<MapStore>> opened = MapStore::open(dir / "no/such/folder/maps.db");
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.error().code, ErrorCode::kIoError);
  EXPECT_THAT(opened.error().message, HasSubstr("no/such/folder/maps.db"));
}

TEST(MapStoreOpen, RefusesBadBusyTimeout) {
  TempDir dir;
  MapStoreOptions options;
  options.busy_timeout_ms = -1;
  EXPECT_EQ(MapStore::open(dir / "maps.db", options).error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace vlp::storage
