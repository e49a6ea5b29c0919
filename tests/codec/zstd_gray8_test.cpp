// The GRAY8_SUB_ZSTD crop encoding: exact round trips at any width (the
// Sub filter's SIMD blocks and their tails), a stride wider than the row,
// and each way a crop can be wrong, with its own error. libzstd itself
// writes the frames the product's encoder never does (no content size, no
// checksum, two frames).
#include <zstd.h>

#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "codec/zstd_gray8.h"

namespace vlp {
namespace {

GrayImage noisy_disc(int w, int h, std::uint32_t seed) {
  GrayImage image(w, h);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(0, 255);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double dx = x - w / 2.0, dy = y - h / 2.0;
      const bool lit = dx * dx + dy * dy < w * h / 9.0;
      // Full-range noise inside: every byte value and every wrap of the
      // mod-256 differences occurs.
      image.at(x, y) = static_cast<std::uint8_t>(lit ? noise(rng) : 10 + (x + y) % 3);
    }
  }
  return image;
}

// The filtered rows in a zstd frame written by libzstd directly, with the
// frame parameters the tests choose.
std::vector<std::uint8_t> raw_frame(const GrayImage& image, bool content_size, bool checksum) {
  std::vector<std::uint8_t> filtered(image.pixels.size());
  for (int y = 0; y < image.height_px; ++y) {
    std::uint8_t left = 0;
    for (int x = 0; x < image.width_px; ++x) {
      const std::uint8_t v = image.pixels[static_cast<std::size_t>(y * image.width_px + x)];
      filtered[static_cast<std::size_t>(y * image.width_px + x)] = static_cast<std::uint8_t>(v - left);
      left = v;
    }
  }
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, content_size ? 1 : 0);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, checksum ? 1 : 0);
  std::vector<std::uint8_t> out(ZSTD_compressBound(filtered.size()));
  const std::size_t n = ZSTD_compress2(cctx, out.data(), out.size(), filtered.data(), filtered.size());
  ZSTD_freeCCtx(cctx);
  EXPECT_FALSE(ZSTD_isError(n));
  out.resize(n);
  return out;
}

std::string error_of(const Expected<GrayImage>& decoded) { return decoded ? "" : decoded.error().message; }

TEST(ZstdGray8, RoundTripsExactlyAtEveryWidth) {
  for (int w : {1, 2, 15, 16, 17, 31, 32, 33, 148, 161}) {
    for (int level : {1, 3, 19}) {
      const GrayImage image = noisy_disc(w, 23, static_cast<std::uint32_t>(w * 7 + level));
      auto encoded = encode_zstd_gray8(image.view(), level);
      ASSERT_TRUE(encoded) << encoded.error().message;
      auto decoded = decode_zstd_gray8(*encoded, w, 23);
      ASSERT_TRUE(decoded) << "width " << w << ": " << decoded.error().message;
      EXPECT_EQ(decoded->pixels, image.pixels) << "width " << w << " level " << level;
    }
  }
}

TEST(ZstdGray8, EncodesAViewWithAWiderStride) {
  const GrayImage frame = noisy_disc(64, 40, 3);
  const GrayImageView view = frame.view().crop(5, 7, 30, 20);
  auto encoded = encode_zstd_gray8(view);
  ASSERT_TRUE(encoded);
  auto decoded = decode_zstd_gray8(*encoded, 30, 20);
  ASSERT_TRUE(decoded) << decoded.error().message;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 30; ++x) ASSERT_EQ(decoded->at(x, y), view.at(x, y)) << x << "," << y;
  }
}

TEST(ZstdGray8, EncoderRefusesBadArguments) {
  const GrayImage image = noisy_disc(8, 8, 1);
  EXPECT_EQ(encode_zstd_gray8(GrayImageView{}).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_zstd_gray8(image.view(), 0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_zstd_gray8(image.view(), 20).error().code, ErrorCode::kInvalidArgument);
  GrayImageView short_stride = image.view();
  short_stride.stride_bytes = 4;
  EXPECT_EQ(encode_zstd_gray8(short_stride).error().code, ErrorCode::kInvalidArgument);
}

TEST(ZstdGray8, TheDeclaredSizeMustMatchTheFrame) {
  const GrayImage image = noisy_disc(40, 30, 2);
  const auto encoded = *encode_zstd_gray8(image.view());
  EXPECT_TRUE(decode_zstd_gray8(encoded, 30, 40)) << "the frame only knows the byte count";
  EXPECT_NE(error_of(decode_zstd_gray8(encoded, 40, 29)).find("holds 1200 bytes"), std::string::npos);
  EXPECT_NE(error_of(decode_zstd_gray8(encoded, 41, 30)).find("needs 1230"), std::string::npos);
  EXPECT_NE(error_of(decode_zstd_gray8(encoded, 0, 30)).find("empty"), std::string::npos);
  EXPECT_NE(error_of(decode_zstd_gray8(encoded, -40, 30)).find("empty"), std::string::npos);
}

TEST(ZstdGray8, LimitsAreCheckedBeforeDecoding) {
  const GrayImage image = noisy_disc(40, 30, 2);
  const auto encoded = *encode_zstd_gray8(image.view());
  PngLimits limits;
  limits.max_pixels = 1199;
  EXPECT_EQ(decode_zstd_gray8(encoded, 40, 30, limits).error().code, ErrorCode::kLimitExceeded);
  limits = {};
  limits.max_width_px = 39;
  EXPECT_EQ(decode_zstd_gray8(encoded, 40, 30, limits).error().code, ErrorCode::kLimitExceeded);
  limits = {};
  limits.max_bytes = encoded.size() - 1;
  EXPECT_EQ(decode_zstd_gray8(encoded, 40, 30, limits).error().code, ErrorCode::kLimitExceeded);
  // A frame that claims a huge content is refused on its header.
  EXPECT_EQ(decode_zstd_gray8(encoded, 16384, 16384).error().code, ErrorCode::kLimitExceeded);
}

// Rewrites the content size a frame's header states (a two-byte field, as
// for 256..65791 bytes), leaving the compressed blocks as they are.
void restate_content_size(std::vector<std::uint8_t>& frame, std::uint32_t content_bytes) {
  const std::uint8_t descriptor = frame[4];
  const bool single_segment = (descriptor >> 5) & 1u;
  ASSERT_EQ(descriptor >> 6, 1) << "expected a two-byte content size field";
  constexpr std::size_t kDictIdBytes[4] = {0, 1, 2, 4};
  const std::size_t at = 5 + (single_segment ? 0 : 1) + kDictIdBytes[descriptor & 3u];
  const std::uint32_t stored = content_bytes - 256;
  frame[at] = static_cast<std::uint8_t>(stored);
  frame[at + 1] = static_cast<std::uint8_t>(stored >> 8);
}

TEST(ZstdGray8, AFrameThatInflatesPastItsStatedSizeIsALimitNotDamage) {
  // The decompression bomb: the header states 40x20 (which the declared size
  // agrees with), the blocks hold 40x30. The server answers it
  // IMAGE_TOO_LARGE (docs/protocol.md), so it is kLimitExceeded.
  auto bomb = *encode_zstd_gray8(noisy_disc(40, 30, 4).view());
  restate_content_size(bomb, 40 * 20);
  ASSERT_EQ(*zstd_gray8_stated_bytes(bomb), 800u);
  auto decoded = decode_zstd_gray8(bomb, 40, 20);
  ASSERT_FALSE(decoded);
  EXPECT_EQ(decoded.error().code, ErrorCode::kLimitExceeded) << decoded.error().message;
  EXPECT_NE(decoded.error().message.find("inflates past"), std::string::npos) << decoded.error().message;
}

TEST(ZstdGray8, BrokenFramesAreParseErrors) {
  const GrayImage image = noisy_disc(40, 30, 2);
  const auto encoded = *encode_zstd_gray8(image.view());
  const auto expect_parse_error = [](const std::vector<std::uint8_t>& bytes, const std::string& words) {
    auto decoded = decode_zstd_gray8(bytes, 40, 30);
    ASSERT_FALSE(decoded) << words;
    EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
    EXPECT_NE(decoded.error().message.find(words), std::string::npos) << decoded.error().message;
  };
  expect_parse_error({}, "truncated frame header");
  expect_parse_error({'P', 'N', 'G', '!', 0, 0, 0, 0}, "not a zstd frame");
  expect_parse_error(std::vector<std::uint8_t>(encoded.begin(), encoded.begin() + 5), "truncated");
  expect_parse_error(std::vector<std::uint8_t>(encoded.begin(), encoded.end() - 1), "truncated");
  std::vector<std::uint8_t> trailing = encoded;
  trailing.push_back(0);
  expect_parse_error(trailing, "1 bytes after the frame");
  std::vector<std::uint8_t> two = encoded;
  two.insert(two.end(), encoded.begin(), encoded.end());
  expect_parse_error(two, "bytes after the frame");
  expect_parse_error(raw_frame(image, false, true), "does not state its content size");
  expect_parse_error(raw_frame(image, true, false), "no content checksum");
  // What libzstd writes with both is what the product's encoder writes.
  EXPECT_EQ(decode_zstd_gray8(raw_frame(image, true, true), 40, 30)->pixels, image.pixels);
}

TEST(ZstdGray8, EveryFlippedBitIsCaughtOrHarmless) {
  // The checksum covers the decoded bytes: a flip anywhere either fails to
  // decode or (in bits the format ignores) decodes to the same picture.
  const GrayImage image = noisy_disc(24, 16, 5);
  const auto encoded = *encode_zstd_gray8(image.view());
  int caught = 0;
  for (std::size_t i = 0; i < encoded.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<std::uint8_t> flipped = encoded;
      flipped[i] = static_cast<std::uint8_t>(flipped[i] ^ (1u << bit));
      auto decoded = decode_zstd_gray8(flipped, 24, 16);
      if (decoded) {
        EXPECT_EQ(decoded->pixels, image.pixels) << "byte " << i << " bit " << bit;
      } else {
        ++caught;
      }
    }
  }
  EXPECT_GT(caught, static_cast<int>(encoded.size()) * 4);
}

TEST(ZstdGray8, StatedBytesReadsOnlyTheHeader) {
  const GrayImage image = noisy_disc(40, 30, 2);
  const auto encoded = *encode_zstd_gray8(image.view());
  EXPECT_EQ(*zstd_gray8_stated_bytes(encoded), 1200u);
  EXPECT_EQ(*zstd_gray8_stated_bytes(std::span(encoded).first(10)), 1200u);
  EXPECT_FALSE(zstd_gray8_stated_bytes(std::span(encoded).first(3)));
}

}  // namespace
}  // namespace vlp
