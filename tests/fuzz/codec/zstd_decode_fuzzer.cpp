// GRAY8_SUB_ZSTD crop bytes from a robot: decoding must fail cleanly, never
// crash, and never allocate past the limits. The first two bytes choose the
// declared width and height (1..64 each, as the Crop message declares them),
// the rest is the crop. Whatever decodes must have the declared size and
// survive re-encoding unchanged; the header check the server's I/O thread
// runs must agree with the decoder.
#include <cstdint>
#include <cstdlib>
#include <span>

#include "codec/zstd_gray8.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const int width = 1 + data[0] % 64;
  const int height = 1 + data[1] % 64;
  const std::span<const std::uint8_t> bytes(data + 2, size - 2);
  vlp::PngLimits limits;
  limits.max_pixels = 64 * 64;
  auto image = vlp::decode_zstd_gray8(bytes, width, height, limits);
  if (!image) return 0;
  if (image->width_px != width || image->height_px != height ||
      image->pixels.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    std::abort();
  }
  auto stated = vlp::zstd_gray8_stated_bytes(bytes);
  if (!stated || *stated != image->pixels.size()) std::abort();
  auto encoded = vlp::encode_zstd_gray8(image->view());
  if (!encoded) std::abort();
  auto again = vlp::decode_zstd_gray8(*encoded, width, height, limits);
  if (!again || again->pixels != image->pixels) std::abort();
  return 0;
}
