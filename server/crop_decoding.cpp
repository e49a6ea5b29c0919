#include "server/crop_decoding.h"

#include <cstring>
#include <string>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"

namespace vlp::server {
namespace {

Expected<GrayImage> decode_one(const EncodedCrop& crop, const PngLimits& limits, const std::string& name) {
  const int width = crop.roi.width_px;
  const int height = crop.roi.height_px;
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(crop.bytes.data());
  const std::span<const std::uint8_t> data{bytes, crop.bytes.size()};
  switch (crop.encoding) {
    case CropEncoding::kRawGray8: {
      if (crop.bytes.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
        return make_error(ErrorCode::kParseError, name + " RAW_GRAY8 size does not match its width and height");
      GrayImage image(width, height);
      std::memcpy(image.pixels.data(), bytes, image.pixels.size());
      return image;
    }
    case CropEncoding::kPng:
    case CropEncoding::kGray8SubZstd: {
      Expected<GrayImage> image = crop.encoding == CropEncoding::kPng ? decode_png_gray8(data, limits)
                                                                      : decode_zstd_gray8(data, width, height, limits);
      if (!image) {
        const bool too_large = image.error().code == ErrorCode::kLimitExceeded;
        return make_error(too_large ? ErrorCode::kLimitExceeded : ErrorCode::kParseError,
                          name + ": " + image.error().message);
      }
      if (image->width_px != width || image->height_px != height) {
        return make_error(ErrorCode::kParseError, name + " decoded to " + std::to_string(image->width_px) + "x" +
                                                      std::to_string(image->height_px) + ", declared " +
                                                      std::to_string(width) + "x" + std::to_string(height));
      }
      return image;
    }
    case CropEncoding::kUnsupported: break;
  }
  return make_error(ErrorCode::kParseError, name + " has an unsupported image encoding");
}

}  // namespace

Expected<DecodedCrops> decode_crops(const EncodedFrame& frame, std::uint32_t max_crop_pixels) {
  DecodedCrops out;
  out.frame.t_ns = frame.t_ns;
  out.images.reserve(frame.crops.size());
  // Crop limits, not the codec's frame defaults: a robot sends LED-ROIs.
  const PngLimits limits = crop_png_limits(max_crop_pixels);
  for (std::size_t i = 0; i < frame.crops.size(); ++i) {
    const EncodedCrop& crop = frame.crops[i];
    const std::string name = "Frame.crops[" + std::to_string(i) + "]";
    if (crop.roi.width_px <= 0 || crop.roi.height_px <= 0)
      return make_error(ErrorCode::kParseError, name + " is empty (" + std::to_string(crop.roi.width_px) + "x" +
                                                    std::to_string(crop.roi.height_px) + ")");
    if (static_cast<std::uint64_t>(crop.roi.width_px) * static_cast<std::uint64_t>(crop.roi.height_px) >
        max_crop_pixels) {
      return make_error(ErrorCode::kLimitExceeded, name + " of " + std::to_string(crop.roi.width_px) + "x" +
                                                       std::to_string(crop.roi.height_px) + " exceeds " +
                                                       std::to_string(max_crop_pixels) + " pixels");
    }
    Expected<GrayImage> image = decode_one(crop, limits, name);
    if (!image) return image.error();
    out.images.push_back(std::move(*image));
  }
  // Views are taken once every image is in place (the vector no longer moves).
  out.frame.crops.reserve(out.images.size());
  for (std::size_t i = 0; i < frame.crops.size(); ++i) {
    const GrayImage& image = out.images[i];
    const Roi& roi = frame.crops[i].roi;
    out.frame.crops.push_back(FrameCrop{image.view(), Roi{roi.x_px, roi.y_px, image.width_px, image.height_px}});
  }
  return out;
}

}  // namespace vlp::server
