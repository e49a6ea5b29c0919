#pragma once
// Buffered CSV output and locale-independent number text (std::to_chars),
// so files written on a robot with a German locale still read back.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp {

// Appends `value` to `out` with a fixed number of decimals ("%.6f").
void append_fixed(std::string& out, double value, int decimals);
// Appends `value` with `digits` significant digits ("%.9g").
void append_general(std::string& out, double value, int digits);
void append_int(std::string& out, std::int64_t value);
// Appends a field, quoted (RFC 4180) only if it holds ',', '"' or spaces at its ends.
void append_text_field(std::string& out, std::string_view text);

// Decimals and digits the format's writers use: micrometres for positions,
// 1e-9 relative for angles and rates, 1e-4 px for image measurements.
inline constexpr int kMetreDecimals = 6;
inline constexpr int kAngleDigits = 9;
inline constexpr int kPixelDecimals = 4;
inline constexpr int kFrequencyDigits = 9;

// One CSV file being written: header first, rows appended through a 64 KiB
// buffer. close() reports any write error the buffer hid. Not thread-safe.
class CsvFileWriter {
 public:
  CsvFileWriter(CsvFileWriter&&) noexcept;
  CsvFileWriter& operator=(CsvFileWriter&&) noexcept;
  ~CsvFileWriter();  // closes, ignoring errors: call close() to see them

  // Creates (or truncates) `path` and writes `header` and a line end.
  static Expected<CsvFileWriter> create(const std::filesystem::path& path, std::string_view header);

  // `line` without its line end.
  Status append_line(std::string_view line);
  Status flush();
  Status close();
  const std::filesystem::path& path() const { return path_; }

 private:
  CsvFileWriter() = default;
  struct FileCloser {
    void operator()(std::FILE* f) const;
  };
  std::filesystem::path path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
};

}  // namespace vlp
