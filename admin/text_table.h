#pragma once
// Aligned plain-text tables and time stamps for people reading a terminal.
//
// Thread safety: a Table is a plain value; the functions are pure.

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace vlp::admin {

class Table {
 public:
  enum class Align { kLeft, kRight };
  struct Column {
    std::string header;
    Align align = Align::kLeft;
  };

  explicit Table(std::vector<Column> columns) : columns_(std::move(columns)) {}

  // Missing cells print empty; extra cells are a caller bug and are dropped.
  void add_row(std::vector<std::string> cells);
  std::size_t rows() const { return rows_.size(); }
  // Columns two spaces apart, headers first, no trailing spaces.
  void print(std::ostream& out) const;

 private:
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// "2026-12-13T06:59:01Z" (UTC, seconds); "-" for 0 (not set).
std::string format_utc(std::int64_t unix_ns);
// "3d 04:05:06", "04:05:06" for a duration in nanoseconds.
std::string format_duration(std::int64_t ns);
// Fixed-point with `decimals` digits.
std::string format_fixed(double value, int decimals);

}  // namespace vlp::admin
