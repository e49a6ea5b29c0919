#include "recording/text_file.h"

#include <cstdio>
#include <random>
#include <system_error>

#include <unistd.h>

namespace vlp {

Expected<std::string> read_text_file(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    const bool missing = ec == std::errc::no_such_file_or_directory;
    return make_error(missing ? ErrorCode::kNotFound : ErrorCode::kIoError,
                      path.string() + ": cannot read (" + ec.message() + ")");
  }
  if (size > max_bytes) {
    return make_error(ErrorCode::kLimitExceeded, path.string() + ": " + std::to_string(size) +
                                                     " bytes, over the limit " + std::to_string(max_bytes));
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return make_error(ErrorCode::kIoError, path.string() + ": cannot open");
  std::string text(static_cast<std::size_t>(size), '\0');
  const std::size_t got = std::fread(text.data(), 1, text.size(), file);
  std::fclose(file);
  if (got != text.size()) return make_error(ErrorCode::kIoError, path.string() + ": short read (file changed?)");
  return text;
}

Status write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  std::random_device random;
  std::filesystem::path temp = path;
  temp += ".tmp-" + std::to_string(random());
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (file == nullptr) return make_error(ErrorCode::kIoError, temp.string() + ": cannot create");
  bool ok = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  // fsync before rename: otherwise a crash can leave the new name on an empty file.
  ok = std::fflush(file) == 0 && ok;
  ok = ::fsync(::fileno(file)) == 0 && ok;
  ok = std::fclose(file) == 0 && ok;
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(temp, ec);
    return make_error(ErrorCode::kIoError, temp.string() + ": write failed");
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return make_error(ErrorCode::kIoError, path.string() + ": cannot replace (" + ec.message() + ")");
  }
  return Status::Ok();
}

}  // namespace vlp
