#include "server/crop_decoding.h"

#include <cstring>
#include <string>

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"

namespace vlp::server {

std::variant<DecodedCrops, Refusal> decode_crops(const v1::Frame& frame, std::uint32_t max_crop_pixels) {
  DecodedCrops out;
  out.frame.t_ns = frame.t_ns();
  out.images.reserve(static_cast<std::size_t>(frame.crops_size()));
  // Crop limits, not the codec's frame defaults: a robot sends LED-ROIs.
  const PngLimits limits = crop_png_limits(max_crop_pixels);
  for (int i = 0; i < frame.crops_size(); ++i) {
    const v1::Crop& crop = frame.crops(i);
    const std::string name = "Frame.crops[" + std::to_string(i) + "]";
    const int width = static_cast<int>(crop.width_px());
    const int height = static_cast<int>(crop.height_px());
    if (std::uint64_t{crop.width_px()} * crop.height_px() > max_crop_pixels) {
      return Refusal{v1::RESULT_CODE_IMAGE_TOO_LARGE, name + " exceeds " + std::to_string(max_crop_pixels) + " pixels",
                     frame.frame_id(), false};
    }
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(crop.data().data());
    if (crop.encoding() == v1::IMAGE_ENCODING_RAW_GRAY8) {
      if (crop.data().size() != std::size_t{crop.width_px()} * crop.height_px()) {
        return Refusal{v1::RESULT_CODE_BAD_IMAGE, name + " RAW_GRAY8 size does not match its width and height",
                       frame.frame_id(), false};
      }
      GrayImage image(width, height);
      std::memcpy(image.pixels.data(), bytes, image.pixels.size());
      out.images.push_back(std::move(image));
    } else if (crop.encoding() == v1::IMAGE_ENCODING_PNG || crop.encoding() == v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD) {
      const std::span<const std::uint8_t> data{bytes, crop.data().size()};
      Expected<GrayImage> image = crop.encoding() == v1::IMAGE_ENCODING_PNG
                                      ? decode_png_gray8(data, limits)
                                      : decode_zstd_gray8(data, width, height, limits);
      if (!image) {
        const bool too_large = image.error().code == ErrorCode::kLimitExceeded;
        return Refusal{too_large ? v1::RESULT_CODE_IMAGE_TOO_LARGE : v1::RESULT_CODE_BAD_IMAGE,
                       name + ": " + image.error().message, frame.frame_id(), false};
      }
      if (image->width_px != width || image->height_px != height) {
        return Refusal{v1::RESULT_CODE_BAD_IMAGE,
                       name + " decoded to " + std::to_string(image->width_px) + "x" +
                           std::to_string(image->height_px) + ", declared " + std::to_string(width) + "x" +
                           std::to_string(height),
                       frame.frame_id(), false};
      }
      out.images.push_back(std::move(*image));
    } else {
      return Refusal{v1::RESULT_CODE_BAD_IMAGE, name + " has an unsupported image encoding", frame.frame_id(), false};
    }
  }
  // Views are taken once every image is in place (the vector no longer moves).
  out.frame.crops.reserve(out.images.size());
  for (int i = 0; i < frame.crops_size(); ++i) {
    const v1::Crop& crop = frame.crops(i);
    const GrayImage& image = out.images[static_cast<std::size_t>(i)];
    out.frame.crops.push_back(FrameCrop{image.view(), Roi{crop.roi_x(), crop.roi_y(), image.width_px, image.height_px}});
  }
  return out;
}

}  // namespace vlp::server
