#include "codec/zstd_gray8.h"

// ZSTD_getFrameHeader (the checksum flag) sits in zstd.h's experimental
// section; libzstd.so exports it.
#define ZSTD_STATIC_LINKING_ONLY
#include <zstd.h>
#include <zstd_errors.h>

#include <memory>
#include <string>

#include "codec/sub_filter.h"

namespace vlp {
namespace {

// The decoder never needs a window larger than the largest image it may
// decode; a frame asking for more is refused instead of allocated.
constexpr int kMaxWindowLog = 26;  // 64 MiB >= kMaxImagePixels bytes (a 64 MP frame)
static_assert((std::uint64_t{1} << kMaxWindowLog) >= kMaxImagePixels);

Error parse_error(const std::string& what) { return make_error(ErrorCode::kParseError, "zstd crop: " + what); }

struct DCtxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};
struct CCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};

// One context per thread, kept (as the PNG codec keeps its libdeflate
// state): creating one costs more than decoding a crop, and a context may
// not be shared between threads.
ZSTD_DCtx* thread_dctx() {
  thread_local std::unique_ptr<ZSTD_DCtx, DCtxDeleter> dctx = [] {
    std::unique_ptr<ZSTD_DCtx, DCtxDeleter> d(ZSTD_createDCtx());
    if (d) ZSTD_DCtx_setParameter(d.get(), ZSTD_d_windowLogMax, kMaxWindowLog);
    return d;
  }();
  return dctx.get();
}

ZSTD_CCtx* thread_cctx() {
  thread_local std::unique_ptr<ZSTD_CCtx, CCtxDeleter> cctx(ZSTD_createCCtx());
  return cctx.get();
}

}  // namespace

Expected<std::vector<std::uint8_t>> encode_zstd_gray8(const GrayImageView& image, int compression_level) {
  if (image.empty()) return make_error(ErrorCode::kInvalidArgument, "zstd encode: empty image");
  if (image.stride_bytes < image.width_px) {
    return make_error(ErrorCode::kInvalidArgument, "zstd encode: stride " + std::to_string(image.stride_bytes) +
                                                       " is shorter than the width " + std::to_string(image.width_px));
  }
  if (compression_level < kMinZstdCompressionLevel || compression_level > kMaxZstdCompressionLevel) {
    return make_error(ErrorCode::kInvalidArgument, "zstd encode: level " + std::to_string(compression_level) +
                                                       " is outside " + std::to_string(kMinZstdCompressionLevel) +
                                                       ".." + std::to_string(kMaxZstdCompressionLevel));
  }
  const auto width = static_cast<std::size_t>(image.width_px);
  const auto height = static_cast<std::size_t>(image.height_px);
  if (std::uint64_t{width} * height > kMaxImagePixels) {
    return make_error(ErrorCode::kInvalidArgument, "zstd encode: " + std::to_string(width) + "x" +
                                                       std::to_string(height) + " exceeds " +
                                                       std::to_string(kMaxImagePixels) + " pixels");
  }
  std::vector<std::uint8_t> filtered(width * height);
  for (std::size_t y = 0; y < height; ++y) {
    codec_detail::apply_sub_filter(image.row(static_cast<int>(y)), &filtered[y * width], width);
  }
  ZSTD_CCtx* cctx = thread_cctx();
  if (cctx == nullptr) return make_error(ErrorCode::kInternal, "zstd encode: out of memory for the compressor");
  std::vector<std::uint8_t> out(ZSTD_compressBound(filtered.size()));
  // The frame header states the content size (ZSTD_compress2 knows it),
  // which the decoder checks against the declared size before it decodes;
  // the content checksum lets it tell a corrupt crop from a dim one.
  ZSTD_CCtx_reset(cctx, ZSTD_reset_session_and_parameters);
  std::size_t set = ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, compression_level);
  if (!ZSTD_isError(set)) set = ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
  if (ZSTD_isError(set)) return make_error(ErrorCode::kInternal, std::string("zstd encode: ") + ZSTD_getErrorName(set));
  const std::size_t written = ZSTD_compress2(cctx, out.data(), out.size(), filtered.data(), filtered.size());
  if (ZSTD_isError(written)) {
    return make_error(ErrorCode::kInternal, std::string("zstd encode: ") + ZSTD_getErrorName(written));
  }
  out.resize(written);
  return out;
}

Expected<std::uint64_t> zstd_gray8_stated_bytes(std::span<const std::uint8_t> bytes) {
  ZSTD_frameHeader header{};
  const std::size_t missing = ZSTD_getFrameHeader(&header, bytes.data(), bytes.size());
  if (ZSTD_isError(missing) || header.frameType != ZSTD_frame) return parse_error("not a zstd frame");
  if (missing != 0) return parse_error("truncated frame header");
  if (header.frameContentSize == ZSTD_CONTENTSIZE_UNKNOWN) {
    return parse_error("the frame does not state its content size");
  }
  if (header.checksumFlag == 0) return parse_error("the frame has no content checksum");
  return std::uint64_t{header.frameContentSize};
}

Expected<GrayImage> decode_zstd_gray8(std::span<const std::uint8_t> bytes, int width_px, int height_px,
                                      const PngLimits& limits) {
  if (bytes.size() > limits.max_bytes) {
    return make_error(ErrorCode::kLimitExceeded, "zstd crop: " + std::to_string(bytes.size()) + " bytes exceed " +
                                                     std::to_string(limits.max_bytes));
  }
  if (width_px <= 0 || height_px <= 0) {
    return parse_error("declared size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                       " is empty");
  }
  const std::uint64_t pixels = std::uint64_t{static_cast<std::uint32_t>(width_px)} *
                               static_cast<std::uint32_t>(height_px);
  if (width_px > limits.max_width_px || height_px > limits.max_height_px || pixels > limits.max_pixels) {
    return make_error(ErrorCode::kLimitExceeded, "zstd crop: " + std::to_string(width_px) + "x" +
                                                     std::to_string(height_px) + " exceeds the limits (" +
                                                     std::to_string(limits.max_width_px) + "x" +
                                                     std::to_string(limits.max_height_px) + ", " +
                                                     std::to_string(limits.max_pixels) + " pixels)");
  }
  const Expected<std::uint64_t> content = zstd_gray8_stated_bytes(bytes);
  if (!content) return content.error();
  if (*content != pixels) {
    return parse_error("the frame holds " + std::to_string(*content) + " bytes, " + std::to_string(width_px) + "x" +
                       std::to_string(height_px) + " needs " + std::to_string(pixels));
  }
  const std::size_t frame_bytes = ZSTD_findFrameCompressedSize(bytes.data(), bytes.size());
  if (ZSTD_isError(frame_bytes)) return parse_error(std::string("truncated frame (") + ZSTD_getErrorName(frame_bytes) + ")");
  if (frame_bytes != bytes.size()) {
    return parse_error(std::to_string(bytes.size() - frame_bytes) + " bytes after the frame");
  }
  ZSTD_DCtx* dctx = thread_dctx();
  if (dctx == nullptr) return make_error(ErrorCode::kInternal, "zstd crop: out of memory for the decompressor");

  GrayImage image(width_px, height_px);
  const std::size_t decoded =
      ZSTD_decompressDCtx(dctx, image.pixels.data(), image.pixels.size(), bytes.data(), bytes.size());
  if (ZSTD_isError(decoded)) {
    // More content than the header states: the decompression bomb, a
    // limit (IMAGE_TOO_LARGE on the wire, docs/protocol.md), not damage.
    if (ZSTD_getErrorCode(decoded) == ZSTD_error_dstSize_tooSmall) {
      return make_error(ErrorCode::kLimitExceeded, "zstd crop: the frame inflates past the declared " +
                                                       std::to_string(width_px) + "x" + std::to_string(height_px) +
                                                       " = " + std::to_string(pixels) + " bytes");
    }
    return parse_error(std::string("corrupt frame (") + ZSTD_getErrorName(decoded) + ")");
  }
  if (decoded != image.pixels.size()) {
    return parse_error("decoded " + std::to_string(decoded) + " bytes, expected " + std::to_string(pixels));
  }
  const auto width = static_cast<std::size_t>(width_px);
  for (int y = 0; y < height_px; ++y) {
    std::uint8_t* row = image.pixels.data() + static_cast<std::size_t>(y) * width;
    codec_detail::undo_sub_filter(row, row, width);
  }
  return image;
}

}  // namespace vlp
