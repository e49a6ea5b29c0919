// map.json from operators and outside tools: any text either parses to a
// map that validates and round-trips, or gives an error.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "recording/map_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto map = vlp::parse_map_json(text, "fuzz/map.json");
  if (!map) return 0;
  if (!vlp::validate(*map)) std::abort();
  auto again = vlp::parse_map_json(vlp::map_to_json(*map), "fuzz/rewritten.json");
  if (!again || again->leds.size() != map->leds.size() || again->building != map->building) std::abort();
  return 0;
}
