#pragma once
// Inner loops over 8-bit rows. The maximum and the run scans use 16-byte
// vectors (GCC/Clang vector extensions: SSE2 on x86, NEON on ARM boards) and
// the sum SSE2's byte sums where there are any, because char pointers may
// alias anything, which keeps the compilers' cheap -O2 vectoriser away from
// the plain loops. Internal to the vision code.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vlp::pixel {

inline constexpr int kBlock = 16;

#if defined(__GNUC__) || defined(__clang__)
#define VLP_PIXEL_VECTORS 1
typedef std::uint8_t Bytes16 __attribute__((vector_size(16)));

inline Bytes16 load16(const std::uint8_t* p) {
  Bytes16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline Bytes16 max16(Bytes16 a, Bytes16 b) { return a > b ? a : b; }
inline std::uint8_t hmax16(Bytes16 v) {
  std::uint8_t m = 0;
  for (int k = 0; k < kBlock; ++k) m = std::max(m, static_cast<std::uint8_t>(v[k]));
  return m;
}
#endif

// Largest of row[0..n).
inline std::uint8_t row_max(const std::uint8_t* row, int n) {
  int x = 0;
  std::uint8_t m = 0;
#ifdef VLP_PIXEL_VECTORS
  if (n >= kBlock) {
    Bytes16 acc = load16(row);
    for (x = kBlock; x + kBlock <= n; x += kBlock) acc = max16(acc, load16(row + x));
    m = hmax16(acc);
  }
#endif
  for (; x < n; ++x) m = std::max(m, row[x]);
  return m;
}

// acc[x] = max(acc[x], row[x]) for x in [0, n).
inline void max_into(std::uint8_t* acc, const std::uint8_t* row, int n) {
  int x = 0;
#ifdef VLP_PIXEL_VECTORS
  for (; x + kBlock <= n; x += kBlock) {
    const Bytes16 m = max16(load16(acc + x), load16(row + x));
    std::memcpy(acc + x, &m, sizeof m);
  }
#endif
  for (; x < n; ++x) acc[x] = std::max(acc[x], row[x]);
}

// Sum of row[0..n) (n < 2^24, so 32-bit lanes never overflow). SSE2's
// sum of absolute differences against zero adds 16 bytes in one step.
inline std::uint32_t row_sum(const std::uint8_t* row, int n) {
  int x = 0;
  std::uint32_t s = 0;
#if defined(__SSE2__)
  __m128i acc = _mm_setzero_si128();
  const __m128i zero = _mm_setzero_si128();
  for (; x + kBlock <= n; x += kBlock) {
    acc = _mm_add_epi64(acc, _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x)), zero));
  }
  s = static_cast<std::uint32_t>(_mm_cvtsi128_si32(acc) + _mm_cvtsi128_si32(_mm_srli_si128(acc, 8)));
#else
  std::uint32_t lanes[8] = {};
  for (; x + 8 <= n; x += 8) {
    for (int k = 0; k < 8; ++k) lanes[k] += row[x + k];
  }
  for (int k = 0; k < 8; ++k) s += lanes[k];
#endif
  for (; x < n; ++x) s += row[x];
  return s;
}

#ifdef VLP_PIXEL_VECTORS
// Index of the first lane set in a compare result (lanes 0 or 0xFF), or
// kBlock when none is: the two 64-bit halves' trailing zero bits / 8.
template <typename Mask>
inline int first_set(Mask mask) {
  static_assert(sizeof(Mask) == kBlock && std::endian::native == std::endian::little);
  std::uint64_t half[2];
  std::memcpy(half, &mask, sizeof half);
  if (half[0] != 0) return __builtin_ctzll(half[0]) / 8;
  if (half[1] != 0) return 8 + __builtin_ctzll(half[1]) / 8;
  return kBlock;
}
#endif

// First x in [from, n) with row[x] >= level, or n. Skips dark blocks whole.
inline int first_at_least(const std::uint8_t* row, int from, int n, std::uint8_t level) {
  int x = from;
#ifdef VLP_PIXEL_VECTORS
  const Bytes16 threshold = Bytes16{} + level;
  for (; x + kBlock <= n; x += kBlock) {
    const int at = first_set(load16(row + x) >= threshold);
    if (at < kBlock) return x + at;
  }
#endif
  while (x < n && row[x] < level) ++x;
  return x;
}

// First x in [from, n) with row[x] < level, or n.
inline int first_below(const std::uint8_t* row, int from, int n, std::uint8_t level) {
  int x = from;
#ifdef VLP_PIXEL_VECTORS
  const Bytes16 threshold = Bytes16{} + level;
  for (; x + kBlock <= n; x += kBlock) {
    const int at = first_set(load16(row + x) < threshold);
    if (at < kBlock) return x + at;
  }
#endif
  while (x < n && row[x] >= level) ++x;
  return x;
}

}  // namespace vlp::pixel
