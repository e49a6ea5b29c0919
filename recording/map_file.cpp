#include "recording/map_file.h"

#include <limits>

#include "recording/json_fields.h"
#include "recording/text_file.h"

namespace vlp {
namespace {

constexpr std::string_view kMapFormat = "vlp-map";
constexpr std::int64_t kMapVersion = 1;

// Checks "format" and "version" first, so that a different file or a newer
// version gets that message rather than one about a field it renamed.
Status check_format(JsonFields& fields, std::string_view expected_format, std::int64_t expected_version) {
  const std::string format = fields.text("format", 64);
  if (!fields.status()) return fields.status();
  if (format != expected_format) {
    fields.fail("format", ErrorCode::kParseError,
                "'" + format + "', expected '" + std::string(expected_format) + "'");
    return fields.status();
  }
  const std::int64_t version = fields.integer("version", 0, std::numeric_limits<std::int32_t>::max());
  if (fields.status() && version != expected_version) {
    fields.fail("version", ErrorCode::kParseError,
                "unsupported version " + std::to_string(version) + " (this reader knows " +
                    std::to_string(expected_version) + ")");
  }
  return fields.status();
}

}  // namespace

Expected<LedMap> parse_map_json(std::string_view text, std::string_view source_name,
                                const MapValidationOptions& options) {
  auto document = parse_json_document(text, source_name, kMaxMapFileBytes);
  if (!document) return document.error();
  const std::string name(source_name);

  JsonFields root(*document, name);
  if (Status s = check_format(root, kMapFormat, kMapVersion); !s) return s.error();
  LedMap map;
  map.building = root.text("building", kMaxBuildingNameBytes);
  const nlohmann::json* leds = root.array("leds");
  if (!root.status()) return root.status().error();
  if (map.building.empty()) root.fail("building", ErrorCode::kInvalidArgument, "empty");
  if (leds->empty()) root.fail("leds", ErrorCode::kInvalidArgument, "empty (a map needs at least one LED)");
  if (leds->size() > kMaxLedsPerMap) {
    root.fail("leds", ErrorCode::kLimitExceeded,
              std::to_string(leds->size()) + " LEDs, over the limit " + std::to_string(kMaxLedsPerMap));
  }
  if (!root.status()) return root.status().error();

  map.leds.reserve(leds->size());
  for (std::size_t i = 0; i < leds->size(); ++i) {
    const std::string where = name + ": leds[" + std::to_string(i) + "]";
    JsonFields led_fields((*leds)[i], where);
    Led led;
    led.id = static_cast<std::uint32_t>(led_fields.integer("id", 0, std::numeric_limits<std::uint32_t>::max()));
    if (!led_fields.status()) return led_fields.status().error();
    // Once the id is known, messages name it too: operators search by id.
    JsonFields fields((*leds)[i], where + " (id " + std::to_string(led.id) + ")");
    led.frequency_hz = fields.finite_number("frequency_hz");
    led.position_m.x() = fields.finite_number("x");
    led.position_m.y() = fields.finite_number("y");
    led.position_m.z() = fields.finite_number("z");
    led.diameter_m = fields.finite_number("diameter_m");
    if (!fields.status()) return fields.status().error();
    map.leds.push_back(led);
  }
  if (Status s = validate(map, options); !s) return make_error(s.error().code, name + ": " + s.error().message);
  return map;
}

std::string map_to_json(const LedMap& map) {
  // ordered_json keeps the format's key order, which people reading diffs of
  // map files expect; 'replace' keeps invalid UTF-8 in a name from throwing.
  const auto dump = [](const nlohmann::ordered_json& value) {
    return value.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  };
  std::string out = "{\n";
  out += "  \"format\": " + dump(std::string(kMapFormat)) + ",\n";
  out += "  \"version\": " + std::to_string(kMapVersion) + ",\n";
  out += "  \"building\": " + dump(map.building) + ",\n";
  out += "  \"leds\": [";
  for (std::size_t i = 0; i < map.leds.size(); ++i) {
    const Led& led = map.leds[i];
    nlohmann::ordered_json item;
    item["id"] = led.id;
    item["frequency_hz"] = led.frequency_hz;
    item["x"] = led.position_m.x();
    item["y"] = led.position_m.y();
    item["z"] = led.position_m.z();
    item["diameter_m"] = led.diameter_m;
    out += (i == 0 ? "\n    " : ",\n    ") + dump(item);
  }
  out += map.leds.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

Expected<LedMap> read_map_file(const std::filesystem::path& path, const MapValidationOptions& options) {
  auto text = read_text_file(path, kMaxMapFileBytes);
  if (!text) return text.error();
  return parse_map_json(*text, path.string(), options);
}

Status write_map_file(const std::filesystem::path& path, const LedMap& map) {
  if (Status s = validate(map); !s) {
    return make_error(s.error().code, path.string() + ": refusing to write an invalid map: " + s.error().message);
  }
  return write_file_atomically(path, map_to_json(map));
}

}  // namespace vlp
