#pragma once
// PNG's Sub row filter (PNG spec 9.2: each byte minus the one to its left,
// mod 256), shared by the PNG codec and the zstd crop codec. Internal to
// codec/.

#include <cstddef>
#include <cstdint>

namespace vlp::codec_detail {

// out[x] = in[x] - in[x - 1] (in[-1] = 0). `in` and `out` must not overlap.
void apply_sub_filter(const std::uint8_t* in, std::uint8_t* out, std::size_t width);

// out[x] = in[x] + out[x - 1] (out[-1] = 0): a running sum along the row.
// `out` may be `in` (decoded in place).
void undo_sub_filter(const std::uint8_t* in, std::uint8_t* out, std::size_t width);

}  // namespace vlp::codec_detail
