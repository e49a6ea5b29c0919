#pragma once
// The hot path of codec/: 8-bit gray, non-interlaced PNG, which is every
// LED crop a robot sends and every frame a recording stores. The chunks are
// walked here and the zlib stream is inflated by libdeflate in one call:
// on the server's crops that is ~5x faster than libpng + zlib's streaming
// inflate (tests/bench/codec/png_codec_bench), which is what decides how
// many robots one server carries. Any other PNG goes through OpenCV
// (png_codec.cpp).
//
// Internal to codec/: png_codec.h is the interface.

#include <cstdint>
#include <span>
#include <vector>

#include "codec/png_header.h"
#include "core/expected.h"
#include "core/image.h"

namespace vlp::codec_detail {

// True when the IHDR describes what this decoder reads.
bool is_gray8_progressive(const PngHeader& header);

// Decodes a PNG whose IHDR (already parsed and checked against the limits)
// is_gray8_progressive. Strict: chunk CRCs, chunk order (IDATs together,
// IEND last), no unknown critical chunk, the zlib checksum, exactly one row
// of (1 + width) filtered bytes per line and legal filter types. Errors:
// kParseError naming what is wrong.
Expected<GrayImage> decode_gray8_png(std::span<const std::uint8_t> bytes, const PngHeader& header);

// Encodes 8-bit gray at compression level 0..9 (checked by the caller; 0
// stores) with the Sub row filter: a row of an LED crop is flat background,
// a plateau and two soft edges, so left differences are small and pack
// ~10% tighter than unfiltered rows at the same speed.
Expected<std::vector<std::uint8_t>> encode_gray8_png(const GrayImageView& image, int compression_level);

}  // namespace vlp::codec_detail
