// The 8-bit gray fast path against libpng, the reference decoder: every row
// filter, any IDAT split, ancillary chunks, and each way a stream can be
// broken. libpng writes the references here because it can be told which
// filter to use; the product's own encoder always writes Sub.
#include <png.h>

#include <csetjmp>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "codec/png_codec.h"
#include "png_test_util.h"

namespace vlp {
namespace {

// Noise over a striped disc: every filter gets non-trivial rows to undo.
GrayImage test_image(int w, int h, std::uint32_t seed) {
  GrayImage image(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(0, 9);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double dx = x - w / 2.0, dy = y - h / 2.0;
      const bool lit = dx * dx + dy * dy < w * h / 9.0 && (y / 5) % 2 == 0;
      image.at(x, y) = static_cast<std::uint8_t>((lit ? 230 : 15) + noise(rng));
    }
  }
  return image;
}

void append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void no_flush(png_structp) {}

// libpng with one filter choice (PNG_FILTER_* mask) and IDAT chunks of at
// most idat_bytes, plus a tEXt chunk before the image data.
std::vector<std::uint8_t> libpng_encode(const GrayImage& image, int filters, std::size_t idat_bytes) {
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png)) != 0) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write the reference image";
    return {};
  }
  png_set_write_fn(png, &out, append, no_flush);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
  png_set_compression_buffer_size(png, idat_bytes);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width_px), static_cast<png_uint_32>(image.height_px), 8,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_text text{};
  char key[] = "Comment";
  char value[] = "reference image";
  text.compression = PNG_TEXT_COMPRESSION_NONE;
  text.key = key;
  text.text = value;
  png_set_text(png, info, &text, 1);
  png_write_info(png, info);
  for (int y = 0; y < image.height_px; ++y) {
    png_write_row(png, const_cast<png_bytep>(image.view().row(y)));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

// Offset of the first chunk of `type`, or 0.
std::size_t find_chunk(const std::vector<std::uint8_t>& png, const char* type) {
  std::size_t offset = 8;
  while (offset + 12 <= png.size()) {
    const std::uint32_t length = (std::uint32_t{png[offset]} << 24) | (std::uint32_t{png[offset + 1]} << 16) |
                                 (std::uint32_t{png[offset + 2]} << 8) | png[offset + 3];
    if (std::memcmp(&png[offset + 4], type, 4) == 0) return offset;
    offset += 12 + length;
  }
  return 0;
}

// Inserts a chunk (with a correct CRC) at `offset`.
void insert_chunk(std::vector<std::uint8_t>& png, std::size_t offset, const char* type,
                  const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> chunk(12 + data.size());
  test::put_be32(chunk.data(), static_cast<std::uint32_t>(data.size()));
  std::memcpy(&chunk[4], type, 4);
  std::copy(data.begin(), data.end(), chunk.begin() + 8);
  test::put_be32(&chunk[8 + data.size()], test::png_crc32(&chunk[4], 4 + data.size()));
  png.insert(png.begin() + static_cast<std::ptrdiff_t>(offset), chunk.begin(), chunk.end());
}

std::string error_of(const std::vector<std::uint8_t>& png) {
  auto decoded = decode_png_gray8(png);
  if (decoded) return "decoded";
  EXPECT_EQ(decoded.error().code, ErrorCode::kParseError) << decoded.error().message;
  return decoded.error().message;
}

TEST(Gray8Png, DecodesEveryRowFilterAsLibpngWroteIt) {
  const GrayImage image = test_image(61, 47, 1);
  for (int filters : {PNG_FILTER_NONE, PNG_FILTER_SUB, PNG_FILTER_UP, PNG_FILTER_AVG, PNG_FILTER_PAETH,
                      PNG_ALL_FILTERS}) {
    const auto png = libpng_encode(image, filters, 8192);
    auto decoded = decode_png_gray8(png);
    ASSERT_TRUE(decoded) << "filters " << filters << ": " << decoded.error().message;
    EXPECT_EQ(decoded->pixels, image.pixels) << "filters " << filters;
  }
}

TEST(Gray8Png, JoinsImageDataSplitOverManyIdatChunks) {
  const GrayImage image = test_image(100, 80, 2);
  const auto png = libpng_encode(image, PNG_FILTER_PAETH, 64);
  auto decoded = decode_png_gray8(png);
  ASSERT_TRUE(decoded) << decoded.error().message;
  EXPECT_EQ(decoded->pixels, image.pixels);
}

TEST(Gray8Png, OwnEncoderWritesWhatLibpngReads) {
  const GrayImage image = test_image(37, 29, 3);
  auto png = encode_png_gray8(image.view(), 1);
  ASSERT_TRUE(png);
  png_image reader{};
  reader.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&reader, png->data(), png->size())) << reader.message;
  reader.format = PNG_FORMAT_GRAY;
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(reader));
  ASSERT_TRUE(png_image_finish_read(&reader, nullptr, pixels.data(), 0, nullptr)) << reader.message;
  EXPECT_EQ(pixels, image.pixels);
}

TEST(Gray8Png, EveryLevelRoundTripsThroughAStridedView) {
  const GrayImage big = test_image(50, 40, 4);
  const GrayImageView crop = big.view().crop(7, 5, 31, 22);
  for (int level = kMinPngCompressionLevel; level <= kMaxPngCompressionLevel; ++level) {
    auto png = encode_png_gray8(crop, level);
    ASSERT_TRUE(png) << level;
    auto decoded = decode_png_gray8(*png);
    ASSERT_TRUE(decoded) << level << ": " << decoded.error().message;
    for (int y = 0; y < crop.height_px; ++y)
      for (int x = 0; x < crop.width_px; ++x) ASSERT_EQ(decoded->at(x, y), crop.at(x, y)) << level;
  }
}

TEST(Gray8Png, NamesEachBrokenPart) {
  const GrayImage image = test_image(40, 30, 5);
  const auto good = libpng_encode(image, PNG_FILTER_SUB, 8192);
  const std::size_t idat = find_chunk(good, "IDAT");
  const std::size_t iend = find_chunk(good, "IEND");
  ASSERT_GT(idat, 0u);
  ASSERT_GT(iend, idat);

  auto bad_crc = good;
  bad_crc[idat + 9] ^= 0x01;  // a data byte: the CRC no longer matches
  EXPECT_NE(error_of(bad_crc).find("(bad CRC)"), std::string::npos);

  auto no_iend = std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(iend));
  EXPECT_NE(error_of(no_iend).find("before IEND"), std::string::npos);

  auto cut_chunk = std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(idat + 20));
  EXPECT_NE(error_of(cut_chunk).find("truncated"), std::string::npos);

  auto critical = good;
  insert_chunk(critical, idat, "ABCD", {1, 2, 3});
  EXPECT_NE(error_of(critical).find("unknown critical chunk ABCD"), std::string::npos);

  auto ancillary = good;
  insert_chunk(ancillary, idat, "abCD", {1, 2, 3});
  EXPECT_EQ(error_of(ancillary), "decoded");

  auto palette = good;
  insert_chunk(palette, idat, "PLTE", {0, 0, 0});
  EXPECT_NE(error_of(palette).find("PLTE"), std::string::npos);

  auto split = libpng_encode(image, PNG_FILTER_SUB, 100);
  const std::size_t second_idat = find_chunk(split, "IDAT") + 12 + 100;
  insert_chunk(split, second_idat, "tIME", {7, 234, 1, 1, 0, 0, 0});
  EXPECT_NE(error_of(split).find("not consecutive"), std::string::npos);

  auto empty_iend = good;
  insert_chunk(empty_iend, find_chunk(empty_iend, "IEND"), "IEND", {0});
  EXPECT_NE(error_of(empty_iend).find("IEND chunk is not empty"), std::string::npos);

  // Taller than the stream: the rows run out.
  auto taller = good;
  test::set_png_size(taller, 40, 31);
  EXPECT_NE(error_of(taller).find("truncated image data"), std::string::npos);
}

TEST(Gray8Png, ImageDataThatInflatesPastItsSizeIsALimitNotDamage) {
  // The decompression bomb: an IHDR smaller than the data. The server
  // answers it IMAGE_TOO_LARGE (docs/protocol.md), so it is kLimitExceeded.
  auto narrower = *encode_png_gray8(test_image(40, 30, 3).view());
  test::set_png_size(narrower, 39, 30);
  auto decoded = decode_png_gray8(narrower);
  ASSERT_FALSE(decoded);
  EXPECT_EQ(decoded.error().code, ErrorCode::kLimitExceeded) << decoded.error().message;
  EXPECT_NE(decoded.error().message.find("inflates past"), std::string::npos) << decoded.error().message;
}

TEST(Gray8Png, RejectsAnIllegalFilterType) {
  // A store-only stream (level 0) puts the filtered bytes in the clear, so a
  // row's filter byte can be changed; the zlib checksum then needs fixing,
  // so rebuild it: row 3's filter byte becomes 5.
  const GrayImage image = test_image(16, 8, 6);
  auto png = encode_png_gray8(image.view(), 0);
  ASSERT_TRUE(png);
  const std::size_t idat = find_chunk(*png, "IDAT");
  // zlib header (2) + stored block header (5), then rows of 17 bytes.
  const std::size_t row3 = idat + 8 + 2 + 5 + 3 * 17;
  ASSERT_EQ((*png)[row3], 1);  // Sub
  (*png)[row3] = 5;
  std::uint32_t a = 1, b = 0;  // Adler-32 over the filtered rows
  for (std::size_t i = idat + 8 + 7; i < idat + 8 + 7 + 8 * 17; ++i) {
    a = (a + (*png)[i]) % 65521;
    b = (b + a) % 65521;
  }
  const std::uint32_t length = (std::uint32_t{(*png)[idat]} << 24) | (std::uint32_t{(*png)[idat + 1]} << 16) |
                               (std::uint32_t{(*png)[idat + 2]} << 8) | (*png)[idat + 3];
  test::put_be32(&(*png)[idat + 8 + length - 4], (b << 16) | a);
  test::put_be32(&(*png)[idat + 8 + length], test::png_crc32(&(*png)[idat + 4], 4 + length));
  EXPECT_NE(error_of(*png).find("row 3 has filter type 5"), std::string::npos);
}

}  // namespace
}  // namespace vlp
