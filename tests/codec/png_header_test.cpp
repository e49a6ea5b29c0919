#include "codec/png_header.h"

#include <gtest/gtest.h>

#include "png_test_util.h"

namespace vlp {
namespace {

TEST(PngHeader, ReadsSizeDepthAndColourType) {
  const auto bytes = test::png_header_bytes(640, 480, 16, 2, 1);
  auto header = parse_png_header(bytes);
  ASSERT_TRUE(header) << header.error().message;
  EXPECT_EQ(header->width_px, 640u);
  EXPECT_EQ(header->height_px, 480u);
  EXPECT_EQ(header->bit_depth, 16);
  EXPECT_EQ(header->color_type, PngColorType::kRgb);
  EXPECT_TRUE(header->interlaced);
  EXPECT_EQ(header->decoded_bytes(), 640u * 480u * 3u * 2u);
}

TEST(PngHeader, RejectsMissingSignature) {
  auto bytes = test::png_header_bytes(4, 4, 8, 0);
  bytes[1] = 'X';
  auto header = parse_png_header(bytes);
  ASSERT_FALSE(header);
  EXPECT_EQ(header.error().code, ErrorCode::kParseError);
  EXPECT_NE(header.error().message.find("signature"), std::string::npos);
}

TEST(PngHeader, RejectsTruncatedHeader) {
  auto bytes = test::png_header_bytes(4, 4, 8, 0);
  bytes.resize(20);
  auto header = parse_png_header(bytes);
  ASSERT_FALSE(header);
  EXPECT_NE(header.error().message.find("truncated"), std::string::npos);
}

TEST(PngHeader, RejectsBadCrc) {
  auto bytes = test::png_header_bytes(4, 4, 8, 0);
  bytes[18] ^= 1;  // width changed without fixing the CRC
  auto header = parse_png_header(bytes);
  ASSERT_FALSE(header);
  EXPECT_NE(header.error().message.find("CRC"), std::string::npos);
}

TEST(PngHeader, RejectsZeroSizeAndIllegalDepths) {
  EXPECT_FALSE(parse_png_header(test::png_header_bytes(0, 4, 8, 0)));
  EXPECT_FALSE(parse_png_header(test::png_header_bytes(4, 0x80000000u, 8, 0)));
  EXPECT_FALSE(parse_png_header(test::png_header_bytes(4, 4, 16, 3)));  // palette has no 16-bit
  EXPECT_FALSE(parse_png_header(test::png_header_bytes(4, 4, 4, 2)));   // RGB needs 8 or 16
  EXPECT_FALSE(parse_png_header(test::png_header_bytes(4, 4, 8, 5)));   // no colour type 5
  EXPECT_FALSE(parse_png_header(test::png_header_bytes(4, 4, 8, 0, 2)));
  EXPECT_TRUE(parse_png_header(test::png_header_bytes(4, 4, 1, 0)));
}

TEST(PngHeader, RejectsOtherFirstChunk) {
  auto bytes = test::png_header_bytes(4, 4, 8, 0);
  bytes[12] = 'i';
  auto header = parse_png_header(bytes);
  ASSERT_FALSE(header);
  EXPECT_NE(header.error().message.find("IHDR"), std::string::npos);
}

}  // namespace
}  // namespace vlp
