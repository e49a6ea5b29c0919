#include "codec/png_header.h"

#include <algorithm>
#include <array>
#include <string>

namespace vlp {
namespace {

constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::uint32_t kIhdrDataBytes = 13;
// The PNG spec limits each dimension to 2^31 - 1.
constexpr std::uint32_t kMaxPngDimension = 0x7FFFFFFFu;

std::uint32_t read_be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// CRC-32 as PNG defines it (ISO 3309, reflected 0xEDB88320), over few bytes
// only, so a table is not worth its cache lines.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

bool bit_depth_allowed(PngColorType type, std::uint8_t depth) {
  switch (type) {
    case PngColorType::kGray:
      return depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16;
    case PngColorType::kPalette:
      return depth == 1 || depth == 2 || depth == 4 || depth == 8;
    case PngColorType::kRgb:
    case PngColorType::kGrayAlpha:
    case PngColorType::kRgbAlpha:
      return depth == 8 || depth == 16;
  }
  return false;
}

Error parse_error(std::string what) { return make_error(ErrorCode::kParseError, "PNG: " + std::move(what)); }

}  // namespace

std::uint64_t PngHeader::decoded_bytes() const {
  std::uint64_t channels = 1;
  switch (color_type) {
    case PngColorType::kGray: channels = 1; break;
    case PngColorType::kGrayAlpha: channels = 2; break;
    case PngColorType::kRgb: channels = 3; break;
    // A palette may carry transparency, which expands to RGBA.
    case PngColorType::kPalette:
    case PngColorType::kRgbAlpha: channels = 4; break;
  }
  const std::uint64_t bytes_per_sample = bit_depth == 16 ? 2 : 1;
  return std::uint64_t{width_px} * std::uint64_t{height_px} * channels * bytes_per_sample;
}

Expected<PngHeader> parse_png_header(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kPngSignature.size() ||
      !std::equal(kPngSignature.begin(), kPngSignature.end(), bytes.begin())) {
    return parse_error("not a PNG file (signature missing)");
  }
  if (bytes.size() < kPngHeaderBytes) {
    return parse_error("truncated: " + std::to_string(bytes.size()) + " bytes, the header alone needs " +
                       std::to_string(kPngHeaderBytes));
  }
  const std::uint8_t* chunk = bytes.data() + kPngSignature.size();
  const std::uint32_t length = read_be32(chunk);
  const std::string type(reinterpret_cast<const char*>(chunk + 4), 4);
  if (type != "IHDR") return parse_error("first chunk is '" + type + "', expected IHDR");
  if (length != kIhdrDataBytes) {
    return parse_error("IHDR length " + std::to_string(length) + ", expected 13");
  }
  const std::uint8_t* data = chunk + 8;
  const std::uint32_t stored_crc = read_be32(data + kIhdrDataBytes);
  if (crc32(chunk + 4, 4 + kIhdrDataBytes) != stored_crc) return parse_error("IHDR CRC mismatch (corrupt header)");

  PngHeader header;
  header.width_px = read_be32(data);
  header.height_px = read_be32(data + 4);
  header.bit_depth = data[8];
  const std::uint8_t color_type = data[9];
  const std::uint8_t compression = data[10];
  const std::uint8_t filter = data[11];
  const std::uint8_t interlace = data[12];

  if (header.width_px == 0 || header.height_px == 0 || header.width_px > kMaxPngDimension ||
      header.height_px > kMaxPngDimension) {
    return parse_error("invalid size " + std::to_string(header.width_px) + "x" + std::to_string(header.height_px));
  }
  if (color_type != 0 && color_type != 2 && color_type != 3 && color_type != 4 && color_type != 6) {
    return parse_error("invalid colour type " + std::to_string(color_type));
  }
  header.color_type = static_cast<PngColorType>(color_type);
  if (!bit_depth_allowed(header.color_type, header.bit_depth)) {
    return parse_error("bit depth " + std::to_string(header.bit_depth) + " is not allowed for colour type " +
                       std::to_string(color_type));
  }
  if (compression != 0) return parse_error("unknown compression method " + std::to_string(compression));
  if (filter != 0) return parse_error("unknown filter method " + std::to_string(filter));
  if (interlace > 1) return parse_error("unknown interlace method " + std::to_string(interlace));
  header.interlaced = interlace == 1;
  return header;
}

}  // namespace vlp
