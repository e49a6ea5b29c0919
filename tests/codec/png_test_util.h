#pragma once
// Helpers for tests that forge PNG headers.
#include <cstdint>
#include <vector>

namespace vlp::test {

inline std::uint32_t png_crc32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

inline void put_be32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

// Signature + IHDR with a correct CRC, and nothing after it.
inline std::vector<std::uint8_t> png_header_bytes(std::uint32_t width, std::uint32_t height, std::uint8_t bit_depth,
                                                  std::uint8_t color_type, std::uint8_t interlace = 0) {
  std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  b.resize(8 + 8 + 13 + 4);
  put_be32(&b[16], width);
  put_be32(&b[20], height);
  b[24] = bit_depth;
  b[25] = color_type;
  b[26] = 0;
  b[27] = 0;
  b[28] = interlace;
  put_be32(&b[29], png_crc32(&b[12], 17));
  return b;
}

// Rewrites the IHDR size of a complete PNG, fixing the CRC.
inline void set_png_size(std::vector<std::uint8_t>& png, std::uint32_t width, std::uint32_t height) {
  put_be32(&png[16], width);
  put_be32(&png[20], height);
  put_be32(&png[29], png_crc32(&png[12], 17));
}

}  // namespace vlp::test
