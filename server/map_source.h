#pragma once
// Where the server's maps come from. The registry (map_registry.h) only needs
// "which buildings, at which version" and "the map of one building"; the
// SQLite store (storage/map_store.h, via store_map_source.h) provides them in
// production and a fake does in tests.
//
// Thread safety: implementations must be safe to call from any one thread at
// a time; the registry serialises its calls.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/expected.h"
#include "core/led_map.h"

namespace vlp::server {

struct MapVersionInfo {
  std::string building;
  std::uint64_t version = 0;
  std::uint32_t led_count = 0;
  std::int64_t updated_unix_ns = 0;
};

struct VersionedMap {
  LedMap map;
  std::uint64_t version = 0;
};

class MapSource {
 public:
  virtual ~MapSource() = default;
  // Every building with a current map.
  virtual Expected<std::vector<MapVersionInfo>> list() = 0;
  // kNotFound if the building has no map.
  virtual Expected<VersionedMap> get(const std::string& building) = 0;
  // Validates and stores a map; returns the new version.
  virtual Expected<MapVersionInfo> put(const LedMap& map) = 0;
  // kNotFound if there was none.
  virtual Status remove(const std::string& building) = 0;
  // A number that moves whenever any process changed any map; nullopt if
  // the source cannot tell (the registry then compares every version).
  virtual std::optional<std::uint64_t> change_counter() { return std::nullopt; }
};

}  // namespace vlp::server
