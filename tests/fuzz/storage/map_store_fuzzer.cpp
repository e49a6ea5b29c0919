// Arbitrary LED maps into the store. The input is a building-name length
// byte, the name, then 44-byte LED records (u32 id, then f64 frequency_hz,
// x, y, z, diameter_m as raw doubles, so NaN, infinities and denormals all
// occur).
// Whatever put_map accepts, get_map must return value for value; whatever it
// refuses must leave the previous map in place.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include "storage/map_store.h"

namespace {

using namespace vlp;
using namespace vlp::storage;

void check(bool condition) {
  if (!condition) std::abort();
}

// One database per fuzzing process, reused across inputs (opening per input
// would measure fsync, not the store); removed when the process exits.
struct FuzzStore {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("vlp-map-store-fuzz-" + std::to_string(::getpid()) + ".db");
  std::unique_ptr<MapStore> store;

  FuzzStore() {
    remove_files();
    Expected<std::unique_ptr<MapStore>> opened = MapStore::open(path);
    check(opened.ok());
    store = std::move(opened.value());
  }
  ~FuzzStore() {
    store.reset();
    remove_files();
  }
  void remove_files() const {
    std::error_code ignored;
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + suffix, ignored);
  }
};

MapStore& store() {
  static FuzzStore instance;
  return *instance.store;
}

double read_double(const std::uint8_t* p) {
  double v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kRecordBytes = 4 + 8 * 5;
  constexpr std::size_t kMaxFuzzLeds = 512;  // keeps one input fast
  if (size < 1) return 0;
  const std::size_t name_bytes = std::min<std::size_t>(data[0], size - 1);
  LedMap map;
  map.building.assign(reinterpret_cast<const char*>(data + 1), name_bytes);
  for (std::size_t offset = 1 + name_bytes; offset + kRecordBytes <= size && map.leds.size() < kMaxFuzzLeds;
       offset += kRecordBytes) {
    Led led;
    std::memcpy(&led.id, data + offset, 4);
    led.frequency_hz = read_double(data + offset + 4);
    led.position_m = Eigen::Vector3d(read_double(data + offset + 12), read_double(data + offset + 20),
                                     read_double(data + offset + 28));
    led.diameter_m = read_double(data + offset + 36);
    map.leds.push_back(led);
  }

  MapStore& s = store();
  Expected<VersionedMap> before = s.get_map(map.building);
  Expected<MapSummary> put = s.put_map(map);
  Expected<VersionedMap> after = s.get_map(map.building);
  if (!put.ok()) {
    // Refused: the building is exactly as it was.
    check(before.ok() == after.ok());
    if (before.ok()) check(before->version == after->version);
    return 0;
  }
  check(after.ok() && after->version == put->version);
  check(after->map.leds.size() == map.leds.size());
  for (std::size_t i = 0; i < map.leds.size(); ++i) {
    const Led& a = after->map.leds[i];
    const Led& b = map.leds[i];
    // Equal, not bit-equal: SQLite stores an integral REAL as an integer, so
    // -0.0 comes back as 0.0. (NaN never passes validation.)
    check(a.id == b.id && a.frequency_hz == b.frequency_hz && a.diameter_m == b.diameter_m);
    check(a.position_m == b.position_m);
  }
  return 0;
}
