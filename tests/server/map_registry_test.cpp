#include "server/map_registry.h"

#include <gtest/gtest.h>

#include "tests/server/fake_map_source.h"

namespace vlp::server {
namespace {

LedMap map_with(std::string building, std::size_t leds) {
  LedMap m;
  m.building = std::move(building);
  m.leds.resize(leds);
  return m;
}

TEST(MapRegistry, UnknownBuildingHasNoSlot) {
  auto source = std::make_shared<FakeSource>();
  MapRegistry registry(source);
  EXPECT_EQ(registry.find("nowhere"), nullptr);
}

TEST(MapRegistry, RefreshPublishesAVersionWrittenElsewhereIntoTheSameSlot) {
  auto source = std::make_shared<FakeSource>();
  ASSERT_TRUE(source->put(map_with("b", 1)).ok());
  MapRegistry registry(source);
  std::shared_ptr<BuildingMapSlot> slot = registry.find("b");
  ASSERT_NE(slot, nullptr);
  EXPECT_EQ(slot->version(), 1u);

  ASSERT_TRUE(source->put(map_with("b", 2)).ok());  // "another process"
  Expected<RefreshResult> r = registry.refresh();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->updated, 1u);
  // The session's slot (held since its Hello) now holds version 2.
  EXPECT_EQ(slot->version(), 2u);
  EXPECT_EQ(slot->current().map->leds.size(), 2u);
}

TEST(MapRegistry, RefreshWithAnUnchangedCounterReadsNothing) {
  auto source = std::make_shared<FakeSource>();
  ASSERT_TRUE(source->put(map_with("b", 1)).ok());
  MapRegistry registry(source);
  ASSERT_NE(registry.find("b"), nullptr);
  ASSERT_TRUE(registry.refresh().ok());
  const int gets = source->gets;
  ASSERT_TRUE(registry.refresh().ok());
  EXPECT_EQ(source->gets, gets);
}

TEST(MapRegistry, DeletedMapLeavesSessionsWithAnEmptySlot) {
  auto source = std::make_shared<FakeSource>();
  ASSERT_TRUE(source->put(map_with("b", 1)).ok());
  MapRegistry registry(source);
  auto slot = registry.find("b");
  ASSERT_TRUE(source->remove("b").ok());
  Expected<RefreshResult> r = registry.refresh();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->removed, 1u);
  EXPECT_EQ(slot->current().map, nullptr);
  EXPECT_EQ(registry.find("b"), nullptr);
}

TEST(MapRegistry, PublishReachesHeldSlotsAtOnce) {
  auto source = std::make_shared<FakeSource>();
  ASSERT_TRUE(source->put(map_with("b", 1)).ok());
  MapRegistry registry(source);
  auto slot = registry.find("b");
  registry.publish("b", std::make_shared<const LedMap>(map_with("b", 5)), 7);
  EXPECT_EQ(slot->version(), 7u);
  EXPECT_EQ(slot->current().map->leds.size(), 5u);
}

TEST(MapRegistry, CatalogueListsEveryStoredBuildingWithoutLoadingThem) {
  auto source = std::make_shared<FakeSource>();
  ASSERT_TRUE(source->put(map_with("a", 2)).ok());
  ASSERT_TRUE(source->put(map_with("b", 3)).ok());
  MapRegistry registry(source);
  EXPECT_TRUE(registry.catalogue().empty()) << "nothing is known before the first map check";
  EXPECT_FALSE(registry.health().checked);
  ASSERT_TRUE(registry.refresh().ok());
  const std::vector<MapVersionInfo> catalogue = registry.catalogue();
  ASSERT_EQ(catalogue.size(), 2u);
  EXPECT_EQ(catalogue[0].building, "a");
  EXPECT_EQ(catalogue[1].led_count, 3u);
  EXPECT_EQ(source->gets, 0) << "listing loads no map";
  EXPECT_TRUE(registry.versions().empty());
  EXPECT_TRUE(registry.health().checked);
  EXPECT_TRUE(registry.health().last_ok);
}

TEST(MapRegistry, PublishAndUnpublishKeepTheCatalogueCurrent) {
  auto source = std::make_shared<FakeSource>();
  MapRegistry registry(source);
  ASSERT_TRUE(registry.refresh().ok());
  registry.publish("c", std::make_shared<const LedMap>(map_with("c", 4)), 9);
  ASSERT_EQ(registry.catalogue().size(), 1u);
  EXPECT_EQ(registry.catalogue()[0].version, 9u);
  EXPECT_EQ(registry.catalogue()[0].led_count, 4u);
  EXPECT_GT(registry.catalogue()[0].updated_unix_ns, 0);
  registry.unpublish("c");
  EXPECT_TRUE(registry.catalogue().empty());
}

TEST(MapRegistry, HealthReportsAStoreThatCannotBeReadAndItsRecovery) {
  auto source = std::make_shared<FakeSource>();
  MapRegistry registry(source);
  ASSERT_TRUE(registry.refresh().ok());
  source->failing = true;
  ++source->counter;
  EXPECT_FALSE(registry.refresh().ok());
  EXPECT_TRUE(registry.health().checked) << "the maps stay known";
  EXPECT_FALSE(registry.health().last_ok);
  EXPECT_NE(registry.health().last_error.find("disk I/O error"), std::string::npos);
  source->failing = false;
  ASSERT_TRUE(registry.refresh().ok());
  EXPECT_TRUE(registry.health().last_ok);
}

}  // namespace
}  // namespace vlp::server
