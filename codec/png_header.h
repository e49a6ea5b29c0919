#pragma once
// The PNG signature and IHDR chunk, read by hand so that a file's claimed
// size is checked against our limits before any decoder allocates for it
// (a 40-byte file can claim to be 2^31 x 2^31 pixels).

#include <cstdint>
#include <span>

#include "core/expected.h"

namespace vlp {

// PNG colour types (PNG spec, 11.2.2).
enum class PngColorType : std::uint8_t {
  kGray = 0,
  kRgb = 2,
  kPalette = 3,
  kGrayAlpha = 4,
  kRgbAlpha = 6,
};

struct PngHeader {
  std::uint32_t width_px = 0;
  std::uint32_t height_px = 0;
  std::uint8_t bit_depth = 0;  // bits per sample (per palette index for kPalette)
  PngColorType color_type = PngColorType::kGray;
  bool interlaced = false;

  // Bytes a decoder needs to hold the image as it comes out of libpng
  // (samples widened to 8 or 16 bits, palette expanded to RGB(A)).
  std::uint64_t decoded_bytes() const;
};

// Bytes of signature + IHDR chunk (length, type, 13 data bytes, CRC).
inline constexpr std::size_t kPngHeaderBytes = 8 + 4 + 4 + 13 + 4;

// Parses and checks the signature and IHDR: the chunk is first, 13 bytes
// long, its CRC matches, sizes are non-zero and at most 2^31 - 1, and the
// bit depth is legal for the colour type. Does not look past the IHDR.
Expected<PngHeader> parse_png_header(std::span<const std::uint8_t> bytes);

}  // namespace vlp
