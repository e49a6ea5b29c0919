#pragma once
// 8-bit grayscale pixels, the only pixel format the core works on. Codecs
// (codec/) turn PNG bytes of any depth or colour into this.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vlp {

// Non-owning view of row-major 8-bit pixels. stride_bytes >= width_px.
struct GrayImageView {
  const std::uint8_t* data = nullptr;
  int width_px = 0;
  int height_px = 0;
  int stride_bytes = 0;

  bool empty() const { return data == nullptr || width_px <= 0 || height_px <= 0; }
  const std::uint8_t* row(int y) const {
    return data + static_cast<std::ptrdiff_t>(y) * stride_bytes;
  }
  std::uint8_t at(int x, int y) const { return row(y)[x]; }
  // A sub-rectangle; the caller keeps it inside the image.
  GrayImageView crop(int x, int y, int w, int h) const {
    return GrayImageView{row(y) + x, w, h, stride_bytes};
  }
};

// Owning, tightly packed 8-bit image.
struct GrayImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> pixels;  // width_px * height_px bytes

  GrayImage() = default;
  GrayImage(int width, int height, std::uint8_t fill = 0)
      : width_px(width),
        height_px(height),
        pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill) {}

  GrayImageView view() const { return GrayImageView{pixels.data(), width_px, height_px, width_px}; }
  std::uint8_t* row(int y) { return pixels.data() + static_cast<std::ptrdiff_t>(y) * width_px; }
  std::uint8_t& at(int x, int y) { return row(y)[x]; }
};

}  // namespace vlp
