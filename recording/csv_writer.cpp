#include "recording/csv_writer.h"

#include <array>
#include <charconv>
#include <string>

namespace vlp {
namespace {

constexpr std::size_t kWriteBufferBytes = 64u << 10;
// Large enough for any finite double in fixed notation with 9 decimals.
constexpr std::size_t kNumberTextBytes = 400;

template <typename... Args>
void append_chars(std::string& out, Args... args) {
  std::array<char, kNumberTextBytes> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), args...);
  if (ec != std::errc()) {
    out += "nan";  // unreachable for finite input; readers reject it loudly
    return;
  }
  out.append(buffer.data(), end);
}

}  // namespace

void append_fixed(std::string& out, double value, int decimals) {
  append_chars(out, value, std::chars_format::fixed, decimals);
}

void append_general(std::string& out, double value, int digits) {
  append_chars(out, value, std::chars_format::general, digits);
}

void append_int(std::string& out, std::int64_t value) { append_chars(out, value); }

void append_text_field(std::string& out, std::string_view text) {
  const bool needs_quotes = text.find_first_of(",\"") != std::string_view::npos ||
                            (!text.empty() && (text.front() == ' ' || text.front() == '\t' ||
                                               text.back() == ' ' || text.back() == '\t'));
  if (!needs_quotes) {
    out += text;
    return;
  }
  out += '"';
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

void CsvFileWriter::FileCloser::operator()(std::FILE* f) const { std::fclose(f); }

CsvFileWriter::CsvFileWriter(CsvFileWriter&&) noexcept = default;
CsvFileWriter& CsvFileWriter::operator=(CsvFileWriter&&) noexcept = default;
CsvFileWriter::~CsvFileWriter() = default;

Expected<CsvFileWriter> CsvFileWriter::create(const std::filesystem::path& path, std::string_view header) {
  CsvFileWriter writer;
  writer.path_ = path;
  writer.file_.reset(std::fopen(path.c_str(), "wb"));
  if (!writer.file_) return make_error(ErrorCode::kIoError, path.string() + ": cannot create");
  std::setvbuf(writer.file_.get(), nullptr, _IOFBF, kWriteBufferBytes);
  if (Status s = writer.append_line(header); !s) return s.error();
  return writer;
}

Status CsvFileWriter::append_line(std::string_view line) {
  if (!file_) return make_error(ErrorCode::kIoError, path_.string() + ": already closed");
  if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() || std::fputc('\n', file_.get()) == EOF) {
    return make_error(ErrorCode::kIoError, path_.string() + ": write failed");
  }
  return Status::Ok();
}

Status CsvFileWriter::flush() {
  if (!file_) return Status::Ok();
  if (std::fflush(file_.get()) != 0) return make_error(ErrorCode::kIoError, path_.string() + ": flush failed");
  return Status::Ok();
}

Status CsvFileWriter::close() {
  if (!file_) return Status::Ok();
  const bool ok = std::fclose(file_.release()) == 0;
  if (!ok) return make_error(ErrorCode::kIoError, path_.string() + ": write failed on close");
  return Status::Ok();
}

}  // namespace vlp
