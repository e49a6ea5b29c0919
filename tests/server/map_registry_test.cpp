#include "server/map_registry.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

// An in-memory store whose versions the test moves, as another process would.
class FakeSource : public MapSource {
 public:
  std::map<std::string, VersionedMap> maps;
  std::uint64_t counter = 0;
  int gets = 0;

  Expected<std::vector<MapVersionInfo>> list() override {
    std::vector<MapVersionInfo> out;
    for (const auto& [b, m] : maps) out.push_back({b, m.version, static_cast<std::uint32_t>(m.map.leds.size()), 0});
    return out;
  }
  Expected<VersionedMap> get(const std::string& b) override {
    ++gets;
    auto it = maps.find(b);
    if (it == maps.end()) return make_error(ErrorCode::kNotFound, "no map for " + b);
    return it->second;
  }
  Expected<MapVersionInfo> put(const LedMap& map) override {
    auto& m = maps[map.building];
    m.map = map;
    ++m.version;
    ++counter;
    return MapVersionInfo{map.building, m.version, 0, 0};
  }
  Status remove(const std::string& b) override {
    maps.erase(b);
    ++counter;
    return Status::Ok();
  }
  std::optional<std::uint64_t> change_counter() override { return counter; }
};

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

}  // namespace
}  // namespace vlp::server
