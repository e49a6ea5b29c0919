#include "codec/png_codec.h"

#include <algorithm>
#include <climits>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "codec/gray8_png.h"
#include "codec/png_header.h"

namespace vlp {
namespace {

Error limit_error(std::string what) { return make_error(ErrorCode::kLimitExceeded, "PNG: " + std::move(what)); }

Status check_limits(const PngHeader& header, const PngLimits& limits) {
  const std::string size = std::to_string(header.width_px) + "x" + std::to_string(header.height_px);
  if (header.width_px > static_cast<std::uint64_t>(limits.max_width_px)) {
    return limit_error("width " + std::to_string(header.width_px) + " over the limit " +
                       std::to_string(limits.max_width_px));
  }
  if (header.height_px > static_cast<std::uint64_t>(limits.max_height_px)) {
    return limit_error("height " + std::to_string(header.height_px) + " over the limit " +
                       std::to_string(limits.max_height_px));
  }
  const std::uint64_t pixels = std::uint64_t{header.width_px} * header.height_px;
  if (pixels > limits.max_pixels) {
    return limit_error(size + " is " + std::to_string(pixels) + " pixels, over the limit " +
                       std::to_string(limits.max_pixels));
  }
  if (header.decoded_bytes() > limits.max_decoded_bytes) {
    return limit_error(size + " at " + std::to_string(header.bit_depth) + " bits would decode to " +
                       std::to_string(header.decoded_bytes()) + " bytes, over the limit " +
                       std::to_string(limits.max_decoded_bytes));
  }
  return Status::Ok();
}

// Reduces any OpenCV decode result (1, 3 or 4 channels of 8 or 16 bits) to
// packed 8-bit gray.
Expected<GrayImage> to_gray8(const cv::Mat& decoded) {
  cv::Mat gray;
  switch (decoded.channels()) {
    case 1: gray = decoded; break;
    case 2: cv::extractChannel(decoded, gray, 0); break;  // gray + alpha
    case 3: cv::cvtColor(decoded, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(decoded, gray, cv::COLOR_BGRA2GRAY); break;
    default:
      return make_error(ErrorCode::kParseError,
                        "PNG: decoder returned " + std::to_string(decoded.channels()) + " channels");
  }
  GrayImage out(gray.cols, gray.rows);
  if (gray.depth() == CV_8U) {
    for (int y = 0; y < gray.rows; ++y) std::memcpy(out.row(y), gray.ptr<std::uint8_t>(y), out.width_px);
    return out;
  }
  if (gray.depth() == CV_16U) {
    // The high byte, exactly: scaling by 1/257 or rounding would move
    // saturated 16-bit pixels off 255 or mid-greys by one.
    for (int y = 0; y < gray.rows; ++y) {
      const std::uint16_t* in = gray.ptr<std::uint16_t>(y);
      std::uint8_t* row = out.row(y);
      for (int x = 0; x < gray.cols; ++x) row[x] = static_cast<std::uint8_t>(in[x] >> 8);
    }
    return out;
  }
  return make_error(ErrorCode::kParseError, "PNG: decoder returned pixel depth " + std::to_string(gray.depth()));
}

}  // namespace

PngLimits crop_png_limits(std::uint64_t max_pixels) {
  PngLimits limits;
  limits.max_pixels = std::min(max_pixels, kMaxCropPngPixels);
  limits.max_width_px = kMaxCropPngSidePx;
  limits.max_height_px = kMaxCropPngSidePx;
  limits.max_decoded_bytes = limits.max_pixels * 8ull;
  // Raw size plus zlib's and PNG's overheads (a filter byte per row, a few
  // bytes per 16 KiB stored block, chunk headers): 1/8 more is ample.
  constexpr std::uint64_t kMinCropPngBytes = 4096;
  limits.max_bytes = static_cast<std::size_t>(std::max(limits.max_decoded_bytes + limits.max_decoded_bytes / 8, kMinCropPngBytes));
  return limits;
}

Expected<GrayImage> decode_png_gray8(std::span<const std::uint8_t> bytes, const PngLimits& limits) {
  if (bytes.size() > limits.max_bytes || bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    return limit_error(std::to_string(bytes.size()) + " bytes, over the limit " + std::to_string(limits.max_bytes));
  }
  auto header = parse_png_header(bytes);
  if (!header) return header.error();
  if (Status s = check_limits(*header, limits); !s) return s.error();

  // 8-bit gray (everything robots and recordings write) has its own fast
  // path; other kinds, which only outside tools produce, go through OpenCV.
  if (codec_detail::is_gray8_progressive(*header)) return codec_detail::decode_gray8_png(bytes, *header);

  cv::Mat decoded;
  try {
    // imdecode only reads the buffer; the Mat header needs a non-const pointer.
    const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1,
                          const_cast<std::uint8_t*>(bytes.data()));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
    // Exactly IMREAD_UNCHANGED: keeps 16-bit samples and skips EXIF rotation.
    decoded = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kParseError, std::string("PNG: corrupt image data (") + e.what() + ")");
  }
  if (decoded.empty()) {
    return make_error(ErrorCode::kParseError, "PNG: corrupt or truncated image data (" + std::to_string(bytes.size()) +
                                                  " bytes for " + std::to_string(header->width_px) + "x" +
                                                  std::to_string(header->height_px) + ")");
  }
  if (static_cast<std::uint64_t>(decoded.cols) != header->width_px ||
      static_cast<std::uint64_t>(decoded.rows) != header->height_px) {
    return make_error(ErrorCode::kParseError, "PNG: decoded " + std::to_string(decoded.cols) + "x" +
                                                  std::to_string(decoded.rows) + " but IHDR says " +
                                                  std::to_string(header->width_px) + "x" +
                                                  std::to_string(header->height_px));
  }
  try {
    return to_gray8(decoded);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kParseError, std::string("PNG: cannot convert to gray (") + e.what() + ")");
  }
}

Expected<std::vector<std::uint8_t>> encode_png_gray8(const GrayImageView& image, int compression_level) {
  if (image.empty()) return make_error(ErrorCode::kInvalidArgument, "PNG encode: empty image");
  if (image.stride_bytes < image.width_px) {
    return make_error(ErrorCode::kInvalidArgument, "PNG encode: stride " + std::to_string(image.stride_bytes) +
                                                       " shorter than width " + std::to_string(image.width_px));
  }
  if (compression_level < kMinPngCompressionLevel || compression_level > kMaxPngCompressionLevel) {
    return make_error(ErrorCode::kInvalidArgument,
                      "PNG encode: compression level " + std::to_string(compression_level) + " outside 0..9");
  }
  return codec_detail::encode_gray8_png(image, compression_level);
}

}  // namespace vlp
