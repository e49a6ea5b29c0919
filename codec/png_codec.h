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
#include "core/image_limits.h"

namespace vlp {

// Two kinds of PNG, two sets of limits (core/image_limits.h): full frames
// (recordings, replay; sensors up to 64 MP) and crops (one LED-ROI each, as
// robots send them; the server passes its configured crop limit). The
// defaults are the frame limits: a caller decoding crops from outside uses
// crop_png_limits().
inline constexpr std::uint64_t kMaxImagePixels = kMaxFramePixels;
// A 64 MP frame of 8-bit gray noise does not compress: 64 MiB of pixels plus
// PNG's per-row and chunk overhead, twice over for the colour a phone writes.
inline constexpr std::size_t kMaxPngBytes = 128u << 20;
inline constexpr int kMaxPngWidthPx = kMaxFrameSidePx;
inline constexpr int kMaxPngHeightPx = kMaxFrameSidePx;
// What the decoder may allocate before converting: 16-bit RGBA of the
// largest allowed image fits.
inline constexpr std::uint64_t kMaxPngDecodedBytes = kMaxImagePixels * 8ull;
// Crops: the largest the decoder takes (core's kMaxCropPixels, 2048x2048
// sides), far below a frame.
inline constexpr std::uint64_t kMaxCropPngPixels = std::uint64_t{1} << 20;
inline constexpr int kMaxCropPngSidePx = 2048;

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

// Limits for one crop of at most `max_pixels` (clamped to kMaxCropPngPixels):
// sides at most kMaxCropPngSidePx, bytes and decoded bytes scaled to the
// pixels (16-bit RGBA of the largest crop, and that again as compressed
// bytes: a PNG never needs more than its raw size plus a little).
PngLimits crop_png_limits(std::uint64_t max_pixels = kMaxCropPngPixels);

// Decodes any PNG (gray, gray+alpha, RGB, RGBA, palette; 1 to 16 bits) to
// 8-bit gray: 16-bit samples keep their high byte (v >> 8), colour becomes
// luma (ITU-R BT.601 weights, as OpenCV's cvtColor), alpha is dropped.
// Errors: kLimitExceeded for sizes over `limits` and for 8-bit gray image
// data that inflates past its IHDR's size, kParseError for anything that is
// not a complete, valid PNG. Never throws.
Expected<GrayImage> decode_png_gray8(std::span<const std::uint8_t> bytes, const PngLimits& limits = {});

// Encodes 8-bit gray as PNG at compression level 0..9 (0 stores, 1 is fast
// and is what robots use for crops; libdeflate's levels, on zlib's scale)
// with the Sub row filter, in one IDAT chunk. Errors: kInvalidArgument for
// an empty view, a stride shorter than the width, or a level outside 0..9.
Expected<std::vector<std::uint8_t>> encode_png_gray8(const GrayImageView& image,
                                                     int compression_level = kDefaultPngCompressionLevel);

}  // namespace vlp
