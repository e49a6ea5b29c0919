#include "codec/gray8_png.h"

#include <libdeflate.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "codec/sub_filter.h"

namespace vlp::codec_detail {
namespace {

constexpr std::array<std::uint8_t, 8> kSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
// Length, type and CRC around every chunk's data.
constexpr std::size_t kChunkOverheadBytes = 12;
constexpr std::uint32_t kMaxChunkBytes = 0x7FFFFFFFu;  // PNG spec 5.3
constexpr std::size_t kIhdrDataBytes = 13;

// PNG row filter types (PNG spec 9.2).
enum RowFilter : std::uint8_t { kNone = 0, kSub = 1, kUp = 2, kAverage = 3, kPaeth = 4 };

Error parse_error(const std::string& what) { return make_error(ErrorCode::kParseError, "PNG: " + what); }

std::uint32_t read_be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

void write_be32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

bool is_chunk_type(const std::uint8_t* type, const char* name) { return std::memcmp(type, name, 4) == 0; }

bool is_letter(std::uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

// Bit 5 of the first byte clear (upper case) marks a chunk a decoder must
// understand (PNG spec 5.4).
bool is_critical(const std::uint8_t* type) { return (type[0] & 0x20u) == 0; }

std::string type_name(const std::uint8_t* type) { return std::string(reinterpret_cast<const char*>(type), 4); }

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};
struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// One per thread, kept: allocating them costs more than decoding a crop, and
// neither may be shared between threads.
libdeflate_decompressor* thread_decompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor(
      libdeflate_alloc_decompressor());
  return decompressor.get();
}

libdeflate_compressor* thread_compressor(int level) {
  thread_local std::array<std::unique_ptr<libdeflate_compressor, CompressorDeleter>, 10> compressors;
  auto& slot = compressors.at(static_cast<std::size_t>(level));
  if (!slot) slot.reset(libdeflate_alloc_compressor(level));
  return slot.get();
}

// The zlib stream of the image: the IDAT chunks' data in order. Points into
// `bytes` when there is one IDAT (what encoders write for crops); otherwise
// the chunks are joined in `joined`.
struct ImageData {
  std::span<const std::uint8_t> stream;
  std::vector<std::uint8_t> joined;
};

Expected<ImageData> collect_image_data(std::span<const std::uint8_t> bytes) {
  ImageData out;
  std::size_t idat_chunks = 0;
  bool idat_ended = false;
  std::size_t offset = kPngHeaderBytes;  // signature and IHDR were checked by parse_png_header
  for (;;) {
    if (bytes.size() - offset < kChunkOverheadBytes) {
      return parse_error("truncated: the data ends at byte " + std::to_string(bytes.size()) + " before IEND");
    }
    const std::uint32_t length = read_be32(&bytes[offset]);
    const std::uint8_t* type = &bytes[offset + 4];
    if (length > kMaxChunkBytes) {
      return parse_error("chunk at byte " + std::to_string(offset) + " claims " + std::to_string(length) + " bytes");
    }
    if (!is_letter(type[0]) || !is_letter(type[1]) || !is_letter(type[2]) || !is_letter(type[3])) {
      return parse_error("chunk at byte " + std::to_string(offset) + " has an invalid type");
    }
    if (bytes.size() - offset - kChunkOverheadBytes < length) {
      return parse_error("truncated: chunk " + type_name(type) + " at byte " + std::to_string(offset) + " needs " +
                         std::to_string(length) + " bytes, " +
                         std::to_string(bytes.size() - offset - kChunkOverheadBytes) + " remain");
    }
    const std::uint8_t* data = type + 4;
    const std::uint32_t stored_crc = read_be32(data + length);
    if (static_cast<std::uint32_t>(libdeflate_crc32(0, type, length + 4u)) != stored_crc) {
      return parse_error("corrupt chunk " + type_name(type) + " at byte " + std::to_string(offset) + " (bad CRC)");
    }
    if (is_chunk_type(type, "IDAT")) {
      if (idat_ended) return parse_error("IDAT chunks are not consecutive");
      if (idat_chunks == 0) {
        out.stream = {data, length};
      } else {
        if (idat_chunks == 1) out.joined.assign(out.stream.begin(), out.stream.end());
        out.joined.insert(out.joined.end(), data, data + length);
      }
      ++idat_chunks;
    } else {
      if (idat_chunks > 0) idat_ended = true;
      if (is_chunk_type(type, "IEND")) {
        if (length != 0) return parse_error("IEND chunk is not empty");
        break;
      }
      if (is_chunk_type(type, "IHDR")) return parse_error("second IHDR chunk");
      if (is_chunk_type(type, "PLTE")) return parse_error("PLTE chunk in a gray image");
      if (is_critical(type)) return parse_error("unknown critical chunk " + type_name(type));
      // Ancillary chunks (text, gamma, time...) say nothing about the pixels.
    }
    offset += kChunkOverheadBytes + length;
  }
  if (idat_chunks == 0) return parse_error("no image data (IDAT chunk)");
  if (idat_chunks > 1) out.stream = out.joined;
  return out;
}

std::uint8_t paeth_predictor(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a);
  const int pb = std::abs(p - b);
  const int pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
  return static_cast<std::uint8_t>(pb <= pc ? b : c);
}

// Undoes one row's filter (one byte per pixel): `up` is the row above,
// already unfiltered, or null for the first row (the spec's row of zeros).
void unfilter_row(std::uint8_t filter, const std::uint8_t* in, const std::uint8_t* up, std::uint8_t* out,
                  std::size_t width) {
  switch (filter) {
    case kNone: std::memcpy(out, in, width); return;
    case kSub: undo_sub_filter(in, out, width); return;
    case kUp:
      if (up == nullptr) {
        std::memcpy(out, in, width);
      } else {
        for (std::size_t x = 0; x < width; ++x) out[x] = static_cast<std::uint8_t>(in[x] + up[x]);
      }
      return;
    case kAverage:
      for (std::size_t x = 0; x < width; ++x) {
        const int left = x > 0 ? out[x - 1] : 0;
        const int above = up != nullptr ? up[x] : 0;
        out[x] = static_cast<std::uint8_t>(in[x] + ((left + above) >> 1));
      }
      return;
    default:  // kPaeth: the caller has checked the type
      for (std::size_t x = 0; x < width; ++x) {
        const int left = x > 0 ? out[x - 1] : 0;
        const int above = up != nullptr ? up[x] : 0;
        const int corner = (x > 0 && up != nullptr) ? up[x - 1] : 0;
        out[x] = static_cast<std::uint8_t>(in[x] + paeth_predictor(left, above, corner));
      }
      return;
  }
}

void put_chunk_header(std::uint8_t* p, std::uint32_t length, const char* type) {
  write_be32(p, length);
  std::memcpy(p + 4, type, 4);
}

// Writes the CRC after a chunk whose header starts at `chunk`.
void put_chunk_crc(std::uint8_t* chunk, std::uint32_t length) {
  write_be32(chunk + 8 + length, static_cast<std::uint32_t>(libdeflate_crc32(0, chunk + 4, length + 4u)));
}

}  // namespace

bool is_gray8_progressive(const PngHeader& header) {
  return header.color_type == PngColorType::kGray && header.bit_depth == 8 && !header.interlaced;
}

Expected<GrayImage> decode_gray8_png(std::span<const std::uint8_t> bytes, const PngHeader& header) {
  if (!is_gray8_progressive(header)) {
    return make_error(ErrorCode::kInternal, "PNG: the 8-bit gray decoder was given another kind of image");
  }
  Expected<ImageData> image_data = collect_image_data(bytes);
  if (!image_data) return image_data.error();

  const std::size_t width = header.width_px;
  const std::size_t height = header.height_px;
  const std::size_t row_bytes = width + 1;  // filter type, then the pixels
  // Crops are inflated into a buffer kept per thread: a fresh one would be
  // zeroed first, a pass as long as the unfiltering, for bytes about to be
  // written. Full frames get their own, so no thread keeps megabytes.
  constexpr std::size_t kKeptInflateBytes = std::size_t{1} << 20;
  thread_local std::vector<std::uint8_t> kept_buffer;
  std::vector<std::uint8_t> own_buffer;
  std::vector<std::uint8_t>& buffer = row_bytes * height <= kKeptInflateBytes ? kept_buffer : own_buffer;
  if (buffer.size() < row_bytes * height) buffer.resize(row_bytes * height);
  const std::span<std::uint8_t> filtered(buffer.data(), row_bytes * height);
  libdeflate_decompressor* decompressor = thread_decompressor();
  if (decompressor == nullptr) return make_error(ErrorCode::kInternal, "PNG: out of memory for the decompressor");
  std::size_t inflated = 0;
  switch (libdeflate_zlib_decompress(decompressor, image_data->stream.data(), image_data->stream.size(),
                                     filtered.data(), filtered.size(), &inflated)) {
    case LIBDEFLATE_SUCCESS: break;
    case LIBDEFLATE_INSUFFICIENT_SPACE:
      // Inflates past its IHDR's size: the decompression bomb, a limit
      // (IMAGE_TOO_LARGE on the wire, docs/protocol.md), not damage.
      return make_error(ErrorCode::kLimitExceeded, "PNG: image data inflates past the " +
                                                       std::to_string(filtered.size()) + " bytes of " +
                                                       std::to_string(width) + "x" + std::to_string(height) + " rows");
    default: return parse_error("corrupt image data: bad zlib stream or checksum");
  }
  if (inflated != filtered.size()) {
    return parse_error("truncated image data: " + std::to_string(inflated) + " of " + std::to_string(filtered.size()) +
                       " bytes of " + std::to_string(width) + "x" + std::to_string(height) + " rows");
  }

  GrayImage out(static_cast<int>(width), static_cast<int>(height));
  for (std::size_t y = 0; y < height; ++y) {
    const std::uint8_t* in = &filtered[y * row_bytes];
    if (in[0] > kPaeth) {
      return parse_error("corrupt image data: row " + std::to_string(y) + " has filter type " + std::to_string(in[0]));
    }
    std::uint8_t* row = out.row(static_cast<int>(y));
    unfilter_row(in[0], in + 1, y > 0 ? row - width : nullptr, row, width);
  }
  return out;
}

Expected<std::vector<std::uint8_t>> encode_gray8_png(const GrayImageView& image, int compression_level) {
  const std::size_t width = static_cast<std::size_t>(image.width_px);
  const std::size_t height = static_cast<std::size_t>(image.height_px);
  const std::size_t row_bytes = width + 1;
  std::vector<std::uint8_t> filtered(row_bytes * height);
  for (std::size_t y = 0; y < height; ++y) {
    const std::uint8_t* in = image.row(static_cast<int>(y));
    std::uint8_t* out = &filtered[y * row_bytes];
    out[0] = kSub;
    apply_sub_filter(in, out + 1, width);
  }

  libdeflate_compressor* compressor = thread_compressor(compression_level);
  if (compressor == nullptr) return make_error(ErrorCode::kInternal, "PNG encode: out of memory for the compressor");
  const std::size_t bound = libdeflate_zlib_compress_bound(compressor, filtered.size());
  if (bound > kMaxChunkBytes) {
    return make_error(ErrorCode::kInvalidArgument, "PNG encode: " + std::to_string(width) + "x" +
                                                       std::to_string(height) + " is too large for one IDAT chunk");
  }
  constexpr std::size_t kIhdrAt = kSignature.size();
  constexpr std::size_t kIdatAt = kIhdrAt + kChunkOverheadBytes + kIhdrDataBytes;
  std::vector<std::uint8_t> png(kIdatAt + kChunkOverheadBytes + bound + kChunkOverheadBytes);
  std::memcpy(png.data(), kSignature.data(), kSignature.size());

  std::uint8_t* ihdr = &png[kIhdrAt];
  put_chunk_header(ihdr, kIhdrDataBytes, "IHDR");
  write_be32(ihdr + 8, static_cast<std::uint32_t>(width));
  write_be32(ihdr + 12, static_cast<std::uint32_t>(height));
  ihdr[16] = 8;  // bit depth
  ihdr[17] = static_cast<std::uint8_t>(PngColorType::kGray);
  ihdr[18] = 0;  // deflate
  ihdr[19] = 0;  // adaptive filtering, the only method
  ihdr[20] = 0;  // not interlaced
  put_chunk_crc(ihdr, kIhdrDataBytes);

  std::uint8_t* idat = &png[kIdatAt];
  const std::size_t compressed =
      libdeflate_zlib_compress(compressor, filtered.data(), filtered.size(), idat + 8, bound);
  if (compressed == 0) return make_error(ErrorCode::kInternal, "PNG encode: the compressor overran its own bound");
  const auto idat_length = static_cast<std::uint32_t>(compressed);
  put_chunk_header(idat, idat_length, "IDAT");
  put_chunk_crc(idat, idat_length);

  std::uint8_t* iend = idat + kChunkOverheadBytes + idat_length;
  put_chunk_header(iend, 0, "IEND");
  put_chunk_crc(iend, 0);
  png.resize(static_cast<std::size_t>(iend - png.data()) + kChunkOverheadBytes);
  return png;
}

}  // namespace vlp::codec_detail
