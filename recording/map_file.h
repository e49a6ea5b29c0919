#pragma once
// The map-file format (map.json of a recording, and what `vlp-admin map
// upload/download` reads and writes):
//   {"format": "vlp-map", "version": 1, "building": "lab-a",
//    "leds": [{"id": 1, "frequency_hz": 1565.4, "x": 1.2, "y": 1.35,
//              "z": 2.73, "diameter_m": 0.15}]}
// Parsing is strict on what the format defines (types, required fields,
// finite numbers, then core validate(LedMap)) and ignores unknown keys.

#include <filesystem>
#include <string>
#include <string_view>

#include "core/expected.h"
#include "core/led_map.h"

namespace vlp {

inline constexpr std::size_t kMaxMapFileBytes = 64u << 20;  // ~500k LEDs of pretty JSON
inline constexpr std::size_t kMaxBuildingNameBytes = 256;

// `source_name` (usually the file's path) starts every error message, e.g.
// "map.json: leds[3] (id 7): field 'diameter_m': expected a number, got string".
// `options` are passed to validate(LedMap).
Expected<LedMap> parse_map_json(std::string_view text, std::string_view source_name,
                                const MapValidationOptions& options = {});

// Pretty-printed, one LED per line, numbers with round-trip precision.
std::string map_to_json(const LedMap& map);

Expected<LedMap> read_map_file(const std::filesystem::path& path, const MapValidationOptions& options = {});

// Validates, then writes atomically (a temporary file in the same folder,
// then rename), so a reader never sees half a map.
Status write_map_file(const std::filesystem::path& path, const LedMap& map);

}  // namespace vlp
