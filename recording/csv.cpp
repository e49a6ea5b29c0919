#include "recording/csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

namespace vlp {
namespace {

constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
// Bad values are quoted in messages; a 60 kB field is cut to this.
constexpr std::size_t kMaxQuotedValueBytes = 48;

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string quote_value(std::string_view value) {
  if (value.size() <= kMaxQuotedValueBytes) return "'" + std::string(value) + "'";
  return "'" + std::string(value.substr(0, kMaxQuotedValueBytes)) + "...'";
}

std::string_view skip_plus(std::string_view text) {
  // from_chars rejects '+', which some writers put before positive numbers;
  // "+-1" stays invalid.
  if (text.size() >= 2 && text.front() == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  return text;
}

}  // namespace

std::optional<std::int64_t> parse_int64(std::string_view text) {
  text = skip_plus(text);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> parse_finite_double(std::string_view text) {
  text = skip_plus(text);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

Expected<CsvReader> CsvReader::open(std::string_view text, std::string source_name,
                                    std::initializer_list<std::string_view> columns) {
  CsvReader reader;
  reader.text_ = text;
  reader.source_name_ = std::move(source_name);
  if (reader.text_.starts_with(kUtf8Bom)) reader.pos_ = kUtf8Bom.size();

  // The header is the first non-blank line; next() reads it like a row.
  auto got = reader.next();
  if (!got) return got.error();
  if (!*got) return make_error(ErrorCode::kParseError, reader.source_name_ + ": empty file, expected a header line");
  reader.rows_ = 0;
  reader.header_fields_ = reader.fields_.size();

  const std::vector<std::string> header = reader.fields_;
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (!header[i].empty() && header[i] == header[j]) {
        return reader.line_error(ErrorCode::kParseError, "column '" + header[i] + "' appears twice in the header");
      }
    }
  }
  for (const std::string_view name : columns) {
    std::size_t index = header.size();
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) index = i;
    }
    if (index == header.size()) {
      std::string have;
      for (const auto& h : header) have += (have.empty() ? "" : ",") + h;
      return reader.line_error(ErrorCode::kParseError,
                               "missing column '" + std::string(name) + "' (header is '" + have + "')");
    }
    reader.names_.emplace_back(name);
    reader.column_index_.push_back(index);
  }
  return reader;
}

Expected<bool> CsvReader::next() {
  while (pos_ < text_.size()) {
    const std::size_t newline = text_.find('\n', pos_);
    const std::size_t end = newline == std::string_view::npos ? text_.size() : newline;
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end == text_.size() ? end : end + 1;
    ++line_;
    if (line.size() > kMaxCsvLineBytes) {
      return line_error(ErrorCode::kLimitExceeded, "line of " + std::to_string(line.size()) +
                                                       " bytes, over the limit " + std::to_string(kMaxCsvLineBytes));
    }
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty()) continue;
    if (header_fields_ != 0 && ++rows_ > kMaxCsvRows) {
      return line_error(ErrorCode::kLimitExceeded, "more than " + std::to_string(kMaxCsvRows) + " rows");
    }
    if (Status s = split_line(line); !s) return s.error();
    if (header_fields_ != 0 && fields_.size() != header_fields_) {
      return line_error(ErrorCode::kParseError, std::to_string(fields_.size()) + " fields, the header has " +
                                                    std::to_string(header_fields_));
    }
    return true;
  }
  return false;
}

Status CsvReader::split_line(std::string_view line) {
  std::size_t count = 0;
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (true) {
    if (count >= kMaxCsvColumns) {
      return line_error(ErrorCode::kLimitExceeded, "more than " + std::to_string(kMaxCsvColumns) + " fields");
    }
    if (fields_.size() <= count) fields_.emplace_back();
    std::string& field = fields_[count++];
    field.clear();
    while (i < n && is_blank(line[i])) ++i;
    if (i < n && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < n) {
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        field += line[i++];
      }
      if (!closed) return line_error(ErrorCode::kParseError, "field " + std::to_string(count) + ": unterminated quote");
      while (i < n && is_blank(line[i])) ++i;
      if (i < n && line[i] != ',') {
        return line_error(ErrorCode::kParseError, "field " + std::to_string(count) + ": text after closing quote");
      }
    } else {
      const std::size_t comma = std::min(line.find(',', i), n);
      field = trim(line.substr(i, comma - i));
      if (field.find('"') != std::string::npos) {
        return line_error(ErrorCode::kParseError, "field " + std::to_string(count) + ": stray '\"' in " +
                                                      quote_value(field));
      }
      i = comma;
    }
    if (i >= n) break;
    ++i;  // the comma; a trailing one means one more, empty, field
  }
  fields_.resize(count);
  return Status::Ok();
}

std::string_view CsvReader::field(std::size_t k) const { return fields_[column_index_[k]]; }

Expected<std::int64_t> CsvReader::int64_field(std::size_t k) const {
  if (auto v = parse_int64(field(k))) return *v;
  return field_error(k, ErrorCode::kParseError, quote_value(field(k)) + " is not an integer");
}

Expected<double> CsvReader::finite_double_field(std::size_t k) const {
  if (auto v = parse_finite_double(field(k))) return *v;
  return field_error(k, ErrorCode::kParseError, quote_value(field(k)) + " is not a finite number");
}

Error CsvReader::field_error(std::size_t k, ErrorCode code, std::string_view what) const {
  return column_error(names_[k], code, what);
}

Error CsvReader::column_error(std::string_view column, ErrorCode code, std::string_view what) const {
  return make_error(code, source_name_ + " line " + std::to_string(line_) + ", field " + std::string(column) + ": " +
                              std::string(what));
}

Error CsvReader::line_error(ErrorCode code, std::string_view what) const {
  return make_error(code, source_name_ + " line " + std::to_string(line_) + ": " + std::string(what));
}

}  // namespace vlp
