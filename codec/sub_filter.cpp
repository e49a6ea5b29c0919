#include "codec/sub_filter.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vlp::codec_detail {

void apply_sub_filter(const std::uint8_t* in, std::uint8_t* out, std::size_t width) {
  if (width == 0) return;
  out[0] = in[0];
  for (std::size_t x = 1; x < width; ++x) out[x] = static_cast<std::uint8_t>(in[x] - in[x - 1]);
}

// Serial byte by byte; with SSE2 (every x86-64) 16 bytes at a time as a
// log-step prefix sum, several times faster on a crop's short rows. Each
// block is loaded before it is stored, so decoding in place is safe.
void undo_sub_filter(const std::uint8_t* in, std::uint8_t* out, std::size_t width) {
  std::size_t x = 0;
#if defined(__SSE2__)
  __m128i carry = _mm_setzero_si128();  // the last decoded byte, in every lane
  for (; x + 16 <= width; x += 16) {
    __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 1));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 2));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 4));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 8));
    v = _mm_add_epi8(v, carry);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), v);
    __m128i last = _mm_srli_si128(v, 15);
    last = _mm_unpacklo_epi8(last, last);
    last = _mm_unpacklo_epi16(last, last);
    carry = _mm_shuffle_epi32(last, 0);
  }
#endif
  std::uint8_t left = x > 0 ? out[x - 1] : 0;
  for (; x < width; ++x) out[x] = left = static_cast<std::uint8_t>(in[x] + left);
}

}  // namespace vlp::codec_detail
