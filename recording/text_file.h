#pragma once
// Whole-file reads with a size limit checked before reading, and atomic
// replacement (temporary file in the same folder, then rename).

#include <filesystem>
#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp {

// kNotFound if absent, kLimitExceeded if larger than max_bytes, kIoError otherwise.
Expected<std::string> read_text_file(const std::filesystem::path& path, std::size_t max_bytes);

// Writes `contents` to "<path>.tmp-<random>", flushes it, then renames it over `path`.
Status write_file_atomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace vlp
