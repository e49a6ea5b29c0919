#pragma once
// 8-bit gray images as left-differenced rows in one zstd frame: the crop
// encoding IMAGE_ENCODING_GRAY8_SUB_ZSTD of the wire protocol
// (docs/protocol.md). The rows are filtered exactly as PNG's Sub filter
// (without PNG's per-row filter byte) and the width_px * height_px filtered
// bytes, row after row, are one zstd frame (RFC 8878) that states its
// content size and carries a content checksum (so a corrupt crop is an
// error, not a different picture). On LED crops this is ~7 % smaller than PNG at level 1 and
// decodes ~1.7x faster (zstd's Huffman literals decode four streams at a
// time, deflate's one symbol at a time): the server's largest per-frame cost
// (docs/benchmarks.md). The size is not in the bytes: it comes with them
// (the Crop message's width_px and height_px), and must match exactly.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "codec/png_codec.h"  // the shared image size limits
#include "core/expected.h"
#include "core/image.h"

namespace vlp {

inline constexpr int kDefaultZstdCompressionLevel = 1;  // fast on board; higher levels gain little on noise
inline constexpr int kMinZstdCompressionLevel = 1;
inline constexpr int kMaxZstdCompressionLevel = 19;

// Encodes 8-bit gray at zstd level 1..19. Errors: kInvalidArgument for an
// empty view, a stride shorter than the width, a level outside 1..19 or an
// image over kMaxImagePixels.
Expected<std::vector<std::uint8_t>> encode_zstd_gray8(const GrayImageView& image,
                                                      int compression_level = kDefaultZstdCompressionLevel);

// The decoded size the frame's header states (a header parse, no decoding):
// what the server checks against the declared size on its I/O thread.
// Errors: kParseError for bytes that are not a zstd frame, do not state it
// or have no content checksum.
Expected<std::uint64_t> zstd_gray8_stated_bytes(std::span<const std::uint8_t> bytes);

// Decodes width_px x height_px. Checked before anything is allocated: the
// size against `limits` (max_bytes, max_width_px, max_height_px,
// max_pixels) and against the content size the frame states. Strict: exactly
// one zstd frame with nothing after it and a matching checksum, decoding to
// exactly width * height bytes. Errors: kLimitExceeded for sizes over the
// limits and for a frame that inflates past its stated size, kParseError
// for anything else that is wrong, naming it. Never throws.
Expected<GrayImage> decode_zstd_gray8(std::span<const std::uint8_t> bytes, int width_px, int height_px,
                                      const PngLimits& limits = {});

}  // namespace vlp
