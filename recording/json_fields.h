#pragma once
// Strict reading of JSON documents from outside (map.json, recording.json):
// a size and nesting limit before parsing, no exception past this file, and
// typed field access whose errors name the file and the field's path:
//   "lab/map.json: leds[3] (id 7): field 'diameter_m': expected a number, got string".
// Internal to recording/.

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/expected.h"

namespace vlp {

// Far deeper than either format needs, shallow enough for any stack.
inline constexpr std::size_t kMaxJsonDepth = 32;

// Parses `text` (at most max_bytes, nesting at most kMaxJsonDepth); syntax
// errors carry nlohmann's line and column.
Expected<nlohmann::json> parse_json_document(std::string_view text, std::string_view source_name,
                                             std::size_t max_bytes);

const char* json_type_name(const nlohmann::json& value);

// Reads fields of one JSON object, keeping the first error so that callers
// read every field and check status() once.
class JsonFields {
 public:
  // `context` starts messages ("map.json: leds[3] (id 7)"); `path` is
  // prepended to field names ("camera." gives 'camera.fx').
  JsonFields(const nlohmann::json& object, std::string context, std::string path = "");

  // Missing keys and wrong types are errors; a failed read returns a zero
  // value (or nullptr) and leaves status() failed.
  const nlohmann::json* field(std::string_view key);
  double finite_number(std::string_view key);
  std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max);
  std::string text(std::string_view key, std::size_t max_bytes);
  // An array of exactly `size` finite numbers, written to out[0..size).
  void number_array(std::string_view key, double* out, std::size_t size);
  const nlohmann::json* array(std::string_view key);
  const nlohmann::json* object(std::string_view key);

  void fail(std::string_view key, ErrorCode code, const std::string& what);
  const Status& status() const { return status_; }
  const std::string& context() const { return context_; }

 private:
  const nlohmann::json& object_;
  std::string context_;
  std::string path_;
  Status status_;
};

}  // namespace vlp
