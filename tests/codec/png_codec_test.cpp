#include "codec/png_codec.h"

#include <filesystem>

#include <unistd.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "codec/png_file.h"
#include "codec/png_header.h"
#include "png_test_util.h"

namespace vlp {
namespace {

std::vector<std::uint8_t> opencv_png(const cv::Mat& mat) {
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".png", mat, out));
  return out;
}

GrayImage gradient(int w, int h) {
  GrayImage image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image.at(x, y) = static_cast<std::uint8_t>((x * 7 + y * 13) & 0xFF);
  return image;
}

TEST(PngCodec, RoundTripsGray8ThroughAStridedView) {
  // A 5x3 crop of a wider image: the encoder must honour the stride.
  const GrayImage full = gradient(11, 6);
  const GrayImageView crop = full.view().crop(2, 1, 5, 3);
  auto png = encode_png_gray8(crop);
  ASSERT_TRUE(png) << png.error().message;
  auto decoded = decode_png_gray8(*png);
  ASSERT_TRUE(decoded) << decoded.error().message;
  ASSERT_EQ(decoded->width_px, 5);
  ASSERT_EQ(decoded->height_px, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_EQ(decoded->at(x, y), crop.at(x, y)) << x << "," << y;
}

TEST(PngCodec, EveryCompressionLevelDecodesToTheSamePixels) {
  const GrayImage image = gradient(32, 20);
  for (int level = kMinPngCompressionLevel; level <= kMaxPngCompressionLevel; ++level) {
    auto png = encode_png_gray8(image.view(), level);
    ASSERT_TRUE(png);
    auto decoded = decode_png_gray8(*png);
    ASSERT_TRUE(decoded);
    EXPECT_EQ(decoded->pixels, image.pixels) << "level " << level;
  }
}

TEST(PngCodec, SixteenBitGrayKeepsTheHighByte) {
  cv::Mat mat(1, 5, CV_16UC1);
  const std::uint16_t values[] = {0x0000, 0x00FF, 0x0100, 0x1234, 0xFFFF};
  for (int x = 0; x < 5; ++x) mat.at<std::uint16_t>(0, x) = values[x];
  auto decoded = decode_png_gray8(opencv_png(mat));
  ASSERT_TRUE(decoded) << decoded.error().message;
  EXPECT_EQ(decoded->pixels, (std::vector<std::uint8_t>{0x00, 0x00, 0x01, 0x12, 0xFF}));
}

TEST(PngCodec, ColourBecomesLuma) {
  cv::Mat bgr(1, 4, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {0, 0, 255};     // red
  bgr.at<cv::Vec3b>(0, 1) = {0, 255, 0};     // green
  bgr.at<cv::Vec3b>(0, 2) = {255, 0, 0};     // blue
  bgr.at<cv::Vec3b>(0, 3) = {90, 90, 90};    // grey stays grey
  auto decoded = decode_png_gray8(opencv_png(bgr));
  ASSERT_TRUE(decoded) << decoded.error().message;
  // BT.601: 0.299 R + 0.587 G + 0.114 B
  EXPECT_EQ(decoded->pixels, (std::vector<std::uint8_t>{76, 150, 29, 90}));
}

TEST(PngCodec, RgbaDropsAlphaAndSixteenBitColourKeepsTheHighByte) {
  cv::Mat bgra(1, 2, CV_8UC4);
  bgra.at<cv::Vec4b>(0, 0) = {200, 200, 200, 0};
  bgra.at<cv::Vec4b>(0, 1) = {10, 10, 10, 255};
  auto decoded = decode_png_gray8(opencv_png(bgra));
  ASSERT_TRUE(decoded) << decoded.error().message;
  EXPECT_EQ(decoded->pixels, (std::vector<std::uint8_t>{200, 10}));

  cv::Mat bgr16(1, 1, CV_16UC3, cv::Scalar(0xAB00, 0xAB00, 0xAB00));
  decoded = decode_png_gray8(opencv_png(bgr16));
  ASSERT_TRUE(decoded) << decoded.error().message;
  EXPECT_EQ(decoded->pixels, (std::vector<std::uint8_t>{0xAB}));
}

TEST(PngCodec, TruncatedDataIsAParseError) {
  const GrayImage image = gradient(64, 64);
  auto png = encode_png_gray8(image.view());
  ASSERT_TRUE(png);
  for (const std::size_t keep : {std::size_t{0}, std::size_t{7}, std::size_t{20}, kPngHeaderBytes, png->size() / 2,
                                 png->size() - 13}) {
    std::vector<std::uint8_t> cut(png->begin(), png->begin() + static_cast<std::ptrdiff_t>(keep));
    auto decoded = decode_png_gray8(cut);
    ASSERT_FALSE(decoded) << "kept " << keep << " of " << png->size() << " bytes";
    EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
    EXPECT_NE(decoded.error().message.find("PNG"), std::string::npos);
  }
}

TEST(PngCodec, CorruptImageDataIsAParseError) {
  const GrayImage image = gradient(64, 64);
  auto png = encode_png_gray8(image.view());
  ASSERT_TRUE(png);
  std::vector<std::uint8_t> corrupt = *png;
  for (std::size_t i = kPngHeaderBytes + 12; i < corrupt.size() - 16; i += 3) corrupt[i] ^= 0x5A;
  auto decoded = decode_png_gray8(corrupt);
  ASSERT_FALSE(decoded);
  EXPECT_EQ(decoded.error().code, ErrorCode::kParseError);
  EXPECT_NE(decoded.error().message.find("corrupt"), std::string::npos);
}

TEST(PngCodec, OversizedHeaderIsRejectedBeforeDecoding) {
  // A real PNG whose IHDR claims 60000 x 60000: were it decoded, libpng
  // would fail on the data; the limit error proves the header was checked first.
  const GrayImage image = gradient(8, 8);
  auto png = encode_png_gray8(image.view());
  ASSERT_TRUE(png);
  test::set_png_size(*png, 60000, 60000);
  PngLimits wide;
  wide.max_width_px = 100000;
  wide.max_height_px = 100000;
  auto decoded = decode_png_gray8(*png, wide);
  ASSERT_FALSE(decoded);
  EXPECT_EQ(decoded.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(decoded.error().message.find("pixels"), std::string::npos) << decoded.error().message;

  auto header_only = decode_png_gray8(test::png_header_bytes(20000, 10, 8, 0));
  ASSERT_FALSE(header_only);
  EXPECT_EQ(header_only.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(header_only.error().message.find("width 20000"), std::string::npos);
}

TEST(PngCodec, EachLimitIsEnforced) {
  const GrayImage image = gradient(40, 30);
  auto png = encode_png_gray8(image.view());
  ASSERT_TRUE(png);
  PngLimits limits;
  limits.max_height_px = 29;
  EXPECT_EQ(decode_png_gray8(*png, limits).error().code, ErrorCode::kLimitExceeded);
  limits = {};
  limits.max_pixels = 40 * 30 - 1;
  EXPECT_EQ(decode_png_gray8(*png, limits).error().code, ErrorCode::kLimitExceeded);
  limits = {};
  limits.max_bytes = png->size() - 1;
  EXPECT_EQ(decode_png_gray8(*png, limits).error().code, ErrorCode::kLimitExceeded);
  limits = {};
  limits.max_decoded_bytes = 40 * 30 - 1;
  EXPECT_EQ(decode_png_gray8(*png, limits).error().code, ErrorCode::kLimitExceeded);
  limits = {};
  limits.max_width_px = 40;
  limits.max_height_px = 30;
  limits.max_pixels = 40 * 30;
  EXPECT_TRUE(decode_png_gray8(*png, limits));
}

TEST(PngCodec, FrameLimitsTakeA64MegapixelSensorAndCropLimitsAreSeparate) {
  // The frame defaults: a 33 MP phone frame (7712x4352, in colour) passes
  // the header checks and fails only on its missing data; past 64 Mi pixels
  // it is refused as too large.
  auto phone = decode_png_gray8(test::png_header_bytes(7712, 4352, 8, 2));
  ASSERT_FALSE(phone);
  EXPECT_EQ(phone.error().code, ErrorCode::kParseError) << phone.error().message;
  auto too_many = decode_png_gray8(test::png_header_bytes(8192, 8193, 8, 0));
  ASSERT_FALSE(too_many);
  EXPECT_EQ(too_many.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(too_many.error().message.find(std::to_string(kMaxFramePixels)), std::string::npos)
      << too_many.error().message;

  // Crops: the caller's pixel limit (never above kMaxCropPngPixels) and
  // sides of at most kMaxCropPngSidePx, whatever the frame limits are.
  const PngLimits crop = crop_png_limits(256 * 256);
  EXPECT_EQ(crop.max_pixels, 256u * 256u);
  EXPECT_EQ(crop.max_width_px, kMaxCropPngSidePx);
  EXPECT_LT(crop.max_bytes, kMaxPngBytes);
  EXPECT_EQ(crop_png_limits(kMaxFramePixels).max_pixels, kMaxCropPngPixels);
  auto frame_as_crop = decode_png_gray8(test::png_header_bytes(7712, 4352, 8, 0), crop);
  ASSERT_FALSE(frame_as_crop);
  EXPECT_EQ(frame_as_crop.error().code, ErrorCode::kLimitExceeded);
  const GrayImage image = gradient(256, 256);
  auto png = encode_png_gray8(image.view());
  ASSERT_TRUE(png);
  EXPECT_TRUE(decode_png_gray8(*png, crop));
  EXPECT_EQ(decode_png_gray8(*png, crop_png_limits(256 * 256 - 1)).error().code, ErrorCode::kLimitExceeded);
}

TEST(PngCodec, NonPngBytesAreRejected) {
  const std::vector<std::uint8_t> jpeg = {0xFF, 0xD8, 0xFF, 0xE0, 0, 0x10, 'J', 'F', 'I', 'F', 0};
  auto decoded = decode_png_gray8(jpeg);
  ASSERT_FALSE(decoded);
  EXPECT_NE(decoded.error().message.find("signature"), std::string::npos);
}

TEST(PngCodec, EncodeRejectsBadArguments) {
  const GrayImage image = gradient(4, 4);
  EXPECT_EQ(encode_png_gray8(GrayImageView{}).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png_gray8(image.view(), 10).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(encode_png_gray8(image.view(), -1).error().code, ErrorCode::kInvalidArgument);
  GrayImageView bad_stride = image.view();
  bad_stride.stride_bytes = 3;
  EXPECT_EQ(encode_png_gray8(bad_stride).error().code, ErrorCode::kInvalidArgument);
}

TEST(PngFile, WritesAndReadsBackAndNamesMissingFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("vlp_png_file_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const GrayImage image = gradient(17, 9);
  ASSERT_TRUE(write_png_file(dir / "a.png", image.view()));
  auto read = read_png_file(dir / "a.png");
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->pixels, image.pixels);

  auto missing = read_png_file(dir / "missing.png");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("missing.png"), std::string::npos);

  PngLimits small;
  small.max_bytes = 10;
  auto too_big = read_png_file(dir / "a.png", small);
  ASSERT_FALSE(too_big);
  EXPECT_EQ(too_big.error().code, ErrorCode::kLimitExceeded);
  EXPECT_NE(too_big.error().message.find("a.png"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vlp
