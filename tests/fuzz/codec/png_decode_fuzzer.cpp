// PNG bytes from a robot or a recording: decoding must fail cleanly, never
// crash, and never allocate past the limits.
#include <cstdint>
#include <cstdlib>
#include <span>

#include "codec/png_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Small limits keep each run fast; the checks are the same at any size.
  vlp::PngLimits limits;
  limits.max_width_px = 1024;
  limits.max_height_px = 1024;
  limits.max_pixels = 1u << 18;
  limits.max_decoded_bytes = 1u << 21;
  auto image = vlp::decode_png_gray8(std::span<const std::uint8_t>(data, size), limits);
  if (!image) return 0;
  if (image->width_px <= 0 || image->height_px <= 0 || image->width_px > limits.max_width_px ||
      image->height_px > limits.max_height_px ||
      image->pixels.size() != static_cast<std::size_t>(image->width_px) * static_cast<std::size_t>(image->height_px)) {
    std::abort();
  }
  // What decodes must survive re-encoding unchanged.
  auto png = vlp::encode_png_gray8(image->view());
  if (!png) std::abort();
  auto again = vlp::decode_png_gray8(*png, limits);
  if (!again || again->pixels != image->pixels) std::abort();
  return 0;
}
