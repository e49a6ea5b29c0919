#pragma once
// PNG bytes <-> 8-bit grayscale images: what robots send and recordings
// store. Every limit is checked on the PNG's own header before decoding, so
// a hostile or corrupt image costs at most a header parse.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/expected.h"
#include "core/image.h"

namespace vlp {

// Defaults sized for the largest camera the project supports (2048x1536)
// with headroom for a sensor four times larger.
inline constexpr std::size_t kMaxPngBytes = 64u << 20;
inline constexpr int kMaxPngWidthPx = 16384;
inline constexpr int kMaxPngHeightPx = 16384;
inline constexpr std::uint64_t kMaxImagePixels = 2048ull * 1536ull * 4ull;
// What the decoder may allocate before converting: 16-bit RGBA of the
// largest allowed image fits.
inline constexpr std::uint64_t kMaxPngDecodedBytes = kMaxImagePixels * 8ull;

inline constexpr int kDefaultPngCompressionLevel = 1;  // fast; ~2x on noisy crops
inline constexpr int kMinPngCompressionLevel = 0;
inline constexpr int kMaxPngCompressionLevel = 9;

struct PngLimits {
  std::size_t max_bytes = kMaxPngBytes;
  int max_width_px = kMaxPngWidthPx;
  int max_height_px = kMaxPngHeightPx;
  std::uint64_t max_pixels = kMaxImagePixels;
  std::uint64_t max_decoded_bytes = kMaxPngDecodedBytes;
};

// Decodes any PNG (gray, gray+alpha, RGB, RGBA, palette; 1 to 16 bits) to
// 8-bit gray: 16-bit samples keep their high byte (v >> 8), colour becomes
// luma (ITU-R BT.601 weights, as OpenCV's cvtColor), alpha is dropped.
// Errors: kLimitExceeded for sizes over `limits`, kParseError for anything
// that is not a complete, valid PNG. Never throws.
Expected<GrayImage> decode_png_gray8(std::span<const std::uint8_t> bytes, const PngLimits& limits = {});

// Encodes 8-bit gray as PNG at compression level 0..9 (0 stores, 1 is fast
// and is what robots use for crops; libdeflate's levels, on zlib's scale)
// with the Sub row filter, in one IDAT chunk. Errors: kInvalidArgument for
// an empty view, a stride shorter than the width, or a level outside 0..9.
Expected<std::vector<std::uint8_t>> encode_png_gray8(const GrayImageView& image,
                                                     int compression_level = kDefaultPngCompressionLevel);

}  // namespace vlp
