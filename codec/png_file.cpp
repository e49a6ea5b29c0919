#include "codec/png_file.h"

#include <cstdio>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace vlp {
namespace {

Error with_path(const std::filesystem::path& path, const Error& error) {
  return make_error(error.code, path.string() + ": " + error.message);
}

}  // namespace

Expected<GrayImage> read_png_file(const std::filesystem::path& path, const PngLimits& limits) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    const bool missing = ec == std::errc::no_such_file_or_directory;
    return make_error(missing ? ErrorCode::kNotFound : ErrorCode::kIoError,
                      path.string() + ": cannot read image (" + ec.message() + ")");
  }
  if (size > limits.max_bytes) {
    return make_error(ErrorCode::kLimitExceeded, path.string() + ": " + std::to_string(size) +
                                                     " bytes, over the PNG limit " + std::to_string(limits.max_bytes));
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    return make_error(ErrorCode::kIoError, path.string() + ": read failed");
  }
  auto image = decode_png_gray8(bytes, limits);
  if (!image) return with_path(path, image.error());
  return image;
}

Status write_png_file(const std::filesystem::path& path, const GrayImageView& image, int compression_level) {
  auto bytes = encode_png_gray8(image, compression_level);
  if (!bytes) return with_path(path, bytes.error());
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return make_error(ErrorCode::kIoError, path.string() + ": cannot create file");
  const bool written = std::fwrite(bytes->data(), 1, bytes->size(), file) == bytes->size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) return make_error(ErrorCode::kIoError, path.string() + ": write failed");
  return Status::Ok();
}

}  // namespace vlp
