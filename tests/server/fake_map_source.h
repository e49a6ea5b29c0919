#pragma once
// A MapSource for server unit tests (map_registry_test, http_service_test).
#include <map>
#include <string>

#include "server/map_source.h"

namespace vlp::server {

// An in-memory store whose versions the test moves, as another process would.
class FakeSource : public MapSource {
 public:
  std::map<std::string, VersionedMap> maps;
  std::uint64_t counter = 0;
  int gets = 0;
  bool failing = false;  // list() fails, as a store that cannot be read

  Expected<std::vector<MapVersionInfo>> list() override {
    if (failing) return make_error(ErrorCode::kIoError, "maps.db: disk I/O error");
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


}  // namespace vlp::server
