// PNG bytes from a robot or a recording: decoding must fail cleanly, never
// crash, and never allocate past the limits. 8-bit gray images, which
// codec/ decodes with its own chunk walker and libdeflate, are checked
// against libpng: whatever vlp accepts, libpng must read to the same pixels.
#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "codec/png_codec.h"
#include "codec/png_header.h"
#include "tests/codec/png_test_util.h"

namespace {

struct Source {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t offset;
};

void read_source(png_structp png, png_bytep out, png_size_t count) {
  auto* source = static_cast<Source*>(png_get_io_ptr(png));
  if (count > source->size - source->offset) png_error(png, "truncated");
  std::memcpy(out, source->data + source->offset, count);
  source->offset += count;
}

void ignore_warning(png_structp, png_const_charp) {}

// libpng's reading of an 8-bit gray image, untransformed, into `pixels`
// (width * height bytes). Only trivially destructible locals: libpng
// longjmps on error.
bool libpng_reads(const std::uint8_t* data, std::size_t size, std::uint8_t* pixels, std::uint32_t width,
                  std::uint32_t height) {
  Source source{data, size, 0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, ignore_warning);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &source, read_source);
  png_read_info(png, info);
  for (std::uint32_t y = 0; y < height; ++y) png_read_row(png, pixels + std::size_t{y} * width, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// Rewrites every chunk's CRC to match its bytes: random mutations almost
// always break a CRC, and the decoder would stop there, never reaching the
// chunk order, zlib and row-filter code behind it.
void fix_chunk_crcs(std::vector<std::uint8_t>& png) {
  std::size_t offset = 8;
  while (offset + 12 <= png.size()) {
    const std::uint32_t length = (std::uint32_t{png[offset]} << 24) | (std::uint32_t{png[offset + 1]} << 16) |
                                 (std::uint32_t{png[offset + 2]} << 8) | png[offset + 3];
    if (length > png.size() - offset - 12) return;
    vlp::test::put_be32(&png[offset + 8 + length], vlp::test::png_crc32(&png[offset + 4], length + 4u));
    offset += 12 + length;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* raw, std::size_t raw_size) {
  // The first byte chooses: odd, fix the CRCs of what follows; even, keep
  // them (so CRC errors are fuzzed too).
  if (raw_size == 0) return 0;
  std::vector<std::uint8_t> input(raw + 1, raw + raw_size);
  if ((raw[0] & 1u) != 0) fix_chunk_crcs(input);
  const std::uint8_t* data = input.data();
  const std::size_t size = input.size();
  // Small limits keep each run fast; the checks are the same at any size.
  vlp::PngLimits limits;
  limits.max_width_px = 1024;
  limits.max_height_px = 1024;
  limits.max_pixels = 1u << 18;
  limits.max_decoded_bytes = 1u << 21;
  const std::span<const std::uint8_t> bytes(data, size);
  auto image = vlp::decode_png_gray8(bytes, limits);
  if (!image) return 0;
  if (image->width_px <= 0 || image->height_px <= 0 || image->width_px > limits.max_width_px ||
      image->height_px > limits.max_height_px ||
      image->pixels.size() != static_cast<std::size_t>(image->width_px) * static_cast<std::size_t>(image->height_px)) {
    std::abort();
  }
  auto header = vlp::parse_png_header(bytes);
  if (!header) std::abort();
  if (header->color_type == vlp::PngColorType::kGray && header->bit_depth == 8 && !header->interlaced) {
    std::vector<std::uint8_t> reference(image->pixels.size());
    if (!libpng_reads(data, size, reference.data(), header->width_px, header->height_px)) std::abort();
    if (reference != image->pixels) std::abort();
  }
  // What decodes must survive re-encoding unchanged.
  auto png = vlp::encode_png_gray8(image->view());
  if (!png) std::abort();
  auto again = vlp::decode_png_gray8(*png, limits);
  if (!again || again->pixels != image->pixels) std::abort();
  return 0;
}
