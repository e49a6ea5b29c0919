#pragma once
// A strict, small CSV reader for the recording format: finds columns by
// their header names (extra columns are ignored, order does not matter),
// parses numbers with std::from_chars (locale independent, no partial
// matches), and names file, line and field in every error:
//   "frames.csv line 17, field t_ns: 'abc' is not an integer".
// Accepted dialect: ',' separators, optional RFC 4180 double quotes (no line
// breaks inside them), "\n" or "\r\n" line ends, an optional UTF-8 byte-order
// mark, blank lines skipped, spaces and tabs around a field trimmed.

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"

namespace vlp {

inline constexpr std::size_t kMaxCsvLineBytes = 64u << 10;
inline constexpr std::size_t kMaxCsvRows = 10'000'000;      // a day of 100 Hz yaw fits
inline constexpr std::size_t kMaxCsvFileBytes = 1ull << 30;
inline constexpr std::size_t kMaxCsvColumns = 256;

// Whole-string number parsing: no leading/trailing characters, no locale.
// A leading '+' is accepted (some writers print it), hex and "inf"/"nan" are not.
std::optional<std::int64_t> parse_int64(std::string_view text);
std::optional<double> parse_finite_double(std::string_view text);

class CsvReader {
 public:
  // Reads the header line of `text` and finds `columns` in it; field(k) then
  // returns the k-th of `columns` in each row. An error if a column is
  // missing, a header name repeats, or the text has no header.
  static Expected<CsvReader> open(std::string_view text, std::string source_name,
                                  std::initializer_list<std::string_view> columns);

  // Advances to the next non-blank row: true if there is one, false at the
  // end. An error for a line over kMaxCsvLineBytes, more than kMaxCsvRows
  // rows, a field count different from the header's, or bad quoting.
  Expected<bool> next();

  // 1-based line number of the current row in the file.
  std::size_t line() const { return line_; }
  const std::string& source_name() const { return source_name_; }

  // The k-th requested column's text in the current row (unquoted, trimmed).
  std::string_view field(std::size_t k) const;

  // Typed access; errors name file, line, field and the bad text.
  Expected<std::int64_t> int64_field(std::size_t k) const;
  Expected<double> finite_double_field(std::size_t k) const;

  // "<file> line <n>, field <name>: <what>" for checks done by the caller.
  Error field_error(std::size_t k, ErrorCode code, std::string_view what) const;
  // The same for a column named by the caller (it need not be requested).
  Error column_error(std::string_view column, ErrorCode code, std::string_view what) const;
  // "<file> line <n>: <what>"
  Error line_error(ErrorCode code, std::string_view what) const;

 private:
  CsvReader() = default;
  Status split_line(std::string_view line);

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::size_t rows_ = 0;
  std::string source_name_;
  std::size_t header_fields_ = 0;
  std::vector<std::string> names_;            // requested column names
  std::vector<std::size_t> column_index_;     // requested k -> position in a row
  std::vector<std::string> fields_;           // current row, all columns
};

}  // namespace vlp
