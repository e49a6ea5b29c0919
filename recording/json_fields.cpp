#include "recording/json_fields.h"

#include <algorithm>
#include <cmath>

namespace vlp {
namespace {

// Nesting depth of arrays and objects, outside strings. Run before parsing
// so that "[[[[..." cannot exhaust the stack in a recursive destructor.
std::size_t max_nesting(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if ((c == ']' || c == '}') && depth > 0) --depth;
  }
  return deepest;
}

}  // namespace

Expected<nlohmann::json> parse_json_document(std::string_view text, std::string_view source_name,
                                             std::size_t max_bytes) {
  const std::string name(source_name);
  if (text.size() > max_bytes) {
    return make_error(ErrorCode::kLimitExceeded, name + ": " + std::to_string(text.size()) +
                                                     " bytes, over the limit " + std::to_string(max_bytes));
  }
  if (max_nesting(text) > kMaxJsonDepth) {
    return make_error(ErrorCode::kLimitExceeded,
                      name + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return make_error(ErrorCode::kParseError, name + ": not valid JSON: " + e.what());
  }
}

const char* json_type_name(const nlohmann::json& value) {
  if (value.is_number()) return "number";
  return value.type_name();
}

JsonFields::JsonFields(const nlohmann::json& object, std::string context, std::string path)
    : object_(object), context_(std::move(context)), path_(std::move(path)) {
  if (!object_.is_object()) {
    status_ = make_error(ErrorCode::kParseError,
                         context_ + ": expected an object" + (path_.empty() ? "" : " for '" + path_ + "'") + ", got " +
                             json_type_name(object_));
  }
}

void JsonFields::fail(std::string_view key, ErrorCode code, const std::string& what) {
  if (!status_) return;
  status_ = make_error(code, context_ + ": field '" + path_ + std::string(key) + "': " + what);
}

const nlohmann::json* JsonFields::field(std::string_view key) {
  if (!status_) return nullptr;
  const auto it = object_.find(key);
  if (it == object_.end()) {
    fail(key, ErrorCode::kParseError, "missing");
    return nullptr;
  }
  return &*it;
}

double JsonFields::finite_number(std::string_view key) {
  const nlohmann::json* value = field(key);
  if (value == nullptr) return 0.0;
  if (!value->is_number()) {
    fail(key, ErrorCode::kParseError, std::string("expected a number, got ") + json_type_name(*value));
    return 0.0;
  }
  const double number = value->get<double>();
  if (!std::isfinite(number)) {
    fail(key, ErrorCode::kInvalidArgument, "not a finite number");
    return 0.0;
  }
  return number;
}

std::int64_t JsonFields::integer(std::string_view key, std::int64_t min, std::int64_t max) {
  const nlohmann::json* value = field(key);
  if (value == nullptr) return 0;
  if (!value->is_number_integer()) {
    fail(key, ErrorCode::kParseError, std::string("expected an integer, got ") +
                                          (value->is_number_float() ? value->dump() : json_type_name(*value)));
    return 0;
  }
  // Unsigned values above INT64_MAX are out of every range we accept.
  if (value->is_number_unsigned() && value->get<std::uint64_t>() > static_cast<std::uint64_t>(max)) {
    fail(key, ErrorCode::kInvalidArgument, value->dump() + " is outside " + std::to_string(min) + ".." +
                                               std::to_string(max));
    return 0;
  }
  const std::int64_t number = value->get<std::int64_t>();
  if (number < min || number > max) {
    fail(key, ErrorCode::kInvalidArgument, std::to_string(number) + " is outside " + std::to_string(min) + ".." +
                                               std::to_string(max));
    return 0;
  }
  return number;
}

std::string JsonFields::text(std::string_view key, std::size_t max_bytes) {
  const nlohmann::json* value = field(key);
  if (value == nullptr) return {};
  if (!value->is_string()) {
    fail(key, ErrorCode::kParseError, std::string("expected a string, got ") + json_type_name(*value));
    return {};
  }
  const auto& s = value->get_ref<const std::string&>();
  if (s.size() > max_bytes) {
    fail(key, ErrorCode::kLimitExceeded,
         std::to_string(s.size()) + " bytes, over the limit " + std::to_string(max_bytes));
    return {};
  }
  return s;
}

void JsonFields::number_array(std::string_view key, double* out, std::size_t size) {
  const nlohmann::json* value = array(key);
  if (value == nullptr) return;
  if (value->size() != size) {
    fail(key, ErrorCode::kParseError,
         "expected " + std::to_string(size) + " numbers, got " + std::to_string(value->size()));
    return;
  }
  for (std::size_t i = 0; i < size; ++i) {
    const nlohmann::json& item = (*value)[i];
    if (!item.is_number()) {
      fail(key, ErrorCode::kParseError,
           "element " + std::to_string(i) + ": expected a number, got " + json_type_name(item));
      return;
    }
    out[i] = item.get<double>();
    if (!std::isfinite(out[i])) {
      fail(key, ErrorCode::kInvalidArgument, "element " + std::to_string(i) + " is not a finite number");
      return;
    }
  }
}

const nlohmann::json* JsonFields::array(std::string_view key) {
  const nlohmann::json* value = field(key);
  if (value == nullptr) return nullptr;
  if (!value->is_array()) {
    fail(key, ErrorCode::kParseError, std::string("expected an array, got ") + json_type_name(*value));
    return nullptr;
  }
  return value;
}

const nlohmann::json* JsonFields::object(std::string_view key) {
  const nlohmann::json* value = field(key);
  if (value == nullptr) return nullptr;
  if (!value->is_object()) {
    fail(key, ErrorCode::kParseError, std::string("expected an object, got ") + json_type_name(*value));
    return nullptr;
  }
  return value;
}

}  // namespace vlp
