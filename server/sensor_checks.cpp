#include "server/sensor_checks.h"

#include <cmath>
#include <string>

#include "codec/png_header.h"
#include "codec/zstd_gray8.h"

namespace vlp::server {
namespace {

Refusal refuse(v1::ResultCode code, std::string message, std::uint64_t frame_id = 0) {
  return Refusal{code, std::move(message), frame_id, false};
}

std::optional<Refusal> check_order(const char* stream, TimeNs t_ns, const std::optional<TimeNs>& last,
                                   std::uint64_t frame_id = 0) {
  if (last && t_ns < *last) {
    return refuse(v1::RESULT_CODE_TIMESTAMP_OUT_OF_ORDER,
                  std::string(stream) + " t_ns " + std::to_string(t_ns) + " is before the previous " + stream +
                      " t_ns " + std::to_string(*last),
                  frame_id);
  }
  return std::nullopt;
}

std::optional<Refusal> check_finite(const char* field, double value) {
  if (std::isfinite(value)) return std::nullopt;
  return refuse(v1::RESULT_CODE_INVALID_VALUE, std::string(field) + " is " + std::to_string(value) +
                                                   ", not a finite number");
}

}  // namespace

std::optional<Refusal> check_wire_time(const char* message, TimeNs t_ns, std::uint64_t frame_id) {
  if (t_ns >= kMinWireTimeNs && t_ns <= kMaxWireTimeNs) return std::nullopt;
  return refuse(v1::RESULT_CODE_INVALID_VALUE,
                std::string(message) + " t_ns " + std::to_string(t_ns) + " is outside [" +
                    std::to_string(kMinWireTimeNs) + ", " + std::to_string(kMaxWireTimeNs) +
                    "] (after 0, before 2^62 ns)",
                frame_id);
}

std::optional<Refusal> SensorStreamChecks::check_yaw(const v1::Yaw& yaw) {
  if (auto r = check_wire_time("Yaw", yaw.t_ns())) return r;
  if (auto r = check_finite("Yaw.yaw_rad", yaw.yaw_rad())) return r;
  if (auto r = check_order("Yaw", yaw.t_ns(), last_yaw_t_ns_)) return r;
  last_yaw_t_ns_ = yaw.t_ns();
  return std::nullopt;
}

std::optional<Refusal> SensorStreamChecks::check_odometry(const v1::Odometry& o) {
  if (auto r = check_wire_time("Odometry", o.t_ns())) return r;
  if (auto r = check_finite("Odometry.x_m", o.x_m())) return r;
  if (auto r = check_finite("Odometry.y_m", o.y_m())) return r;
  if (auto r = check_finite("Odometry.yaw_rad", o.yaw_rad())) return r;
  if (auto r = check_finite("Odometry.vx_mps", o.vx_mps())) return r;
  if (auto r = check_finite("Odometry.wz_radps", o.wz_radps())) return r;
  if (auto r = check_order("Odometry", o.t_ns(), last_odometry_t_ns_)) return r;
  last_odometry_t_ns_ = o.t_ns();
  return std::nullopt;
}

std::optional<Refusal> SensorStreamChecks::check_frame(const v1::Frame& frame) {
  const std::uint64_t id = frame.frame_id();
  if (auto r = check_wire_time("Frame", frame.t_ns(), id)) return r;
  if (frame.sensor_width_px() != static_cast<std::uint32_t>(camera_.width_px) ||
      frame.sensor_height_px() != static_cast<std::uint32_t>(camera_.height_px)) {
    return refuse(v1::RESULT_CODE_INVALID_VALUE,
                  "Frame sensor size " + std::to_string(frame.sensor_width_px()) + "x" +
                      std::to_string(frame.sensor_height_px()) + " differs from the Hello camera's " +
                      std::to_string(camera_.width_px) + "x" + std::to_string(camera_.height_px),
                  id);
  }
  if (static_cast<std::uint32_t>(frame.crops_size()) > limits_.max_crops_per_frame) {
    return refuse(v1::RESULT_CODE_INVALID_VALUE,
                  "Frame has " + std::to_string(frame.crops_size()) + " crops, the limit is " +
                      std::to_string(limits_.max_crops_per_frame),
                  id);
  }
  for (int i = 0; i < frame.crops_size(); ++i) {
    const v1::Crop& crop = frame.crops(i);
    const std::string name = "Frame.crops[" + std::to_string(i) + "]";
    const std::uint64_t pixels = std::uint64_t{crop.width_px()} * crop.height_px();
    if (pixels == 0) return refuse(v1::RESULT_CODE_BAD_IMAGE, name + " is empty (0 pixels)", id);
    if (pixels > limits_.max_crop_pixels) {
      return refuse(v1::RESULT_CODE_IMAGE_TOO_LARGE,
                    name + " is " + std::to_string(crop.width_px()) + "x" + std::to_string(crop.height_px()) +
                        " = " + std::to_string(pixels) + " pixels, the limit is " +
                        std::to_string(limits_.max_crop_pixels),
                    id);
    }
    const std::int64_t right = std::int64_t{crop.roi_x()} + crop.width_px();
    const std::int64_t bottom = std::int64_t{crop.roi_y()} + crop.height_px();
    if (crop.roi_x() < 0 || crop.roi_y() < 0 || right > camera_.width_px || bottom > camera_.height_px) {
      return refuse(v1::RESULT_CODE_INVALID_VALUE,
                    name + " at (" + std::to_string(crop.roi_x()) + ", " + std::to_string(crop.roi_y()) + ") size " +
                        std::to_string(crop.width_px()) + "x" + std::to_string(crop.height_px()) +
                        " reaches outside the sensor",
                    id);
    }
    switch (crop.encoding()) {
      case v1::IMAGE_ENCODING_RAW_GRAY8:
        if (crop.data().size() != pixels) {
          return refuse(v1::RESULT_CODE_BAD_IMAGE,
                        name + " RAW_GRAY8 data is " + std::to_string(crop.data().size()) + " bytes, expected " +
                            std::to_string(pixels),
                        id);
        }
        break;
      case v1::IMAGE_ENCODING_PNG: {
        const auto* bytes = reinterpret_cast<const std::uint8_t*>(crop.data().data());
        Expected<PngHeader> header = parse_png_header({bytes, crop.data().size()});
        if (!header) return refuse(v1::RESULT_CODE_BAD_IMAGE, name + ": " + header.error().message, id);
        if (header->width_px != crop.width_px() || header->height_px != crop.height_px()) {
          // A PNG larger than declared is the oversized-image attack; smaller is just wrong.
          const bool larger = std::uint64_t{header->width_px} * header->height_px > pixels;
          return refuse(larger ? v1::RESULT_CODE_IMAGE_TOO_LARGE : v1::RESULT_CODE_BAD_IMAGE,
                        name + " PNG is " + std::to_string(header->width_px) + "x" +
                            std::to_string(header->height_px) + ", declared " + std::to_string(crop.width_px()) +
                            "x" + std::to_string(crop.height_px()),
                        id);
        }
        break;
      }
      case v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD: {
        const auto* bytes = reinterpret_cast<const std::uint8_t*>(crop.data().data());
        Expected<std::uint64_t> stated = zstd_gray8_stated_bytes({bytes, crop.data().size()});
        if (!stated) return refuse(v1::RESULT_CODE_BAD_IMAGE, name + ": " + stated.error().message, id);
        if (*stated != pixels) {
          return refuse(*stated > pixels ? v1::RESULT_CODE_IMAGE_TOO_LARGE : v1::RESULT_CODE_BAD_IMAGE,
                        name + " zstd frame holds " + std::to_string(*stated) + " bytes, declared " +
                            std::to_string(crop.width_px()) + "x" + std::to_string(crop.height_px()),
                        id);
        }
        break;
      }
      default:
        return refuse(v1::RESULT_CODE_BAD_IMAGE,
                      name + " has image encoding " + std::to_string(crop.encoding()) +
                          ", expected PNG, RAW_GRAY8 or GRAY8_SUB_ZSTD",
                      id);
    }
  }
  if (auto r = check_order("Frame", frame.t_ns(), last_frame_t_ns_, id)) return r;
  last_frame_t_ns_ = frame.t_ns();
  return std::nullopt;
}

}  // namespace vlp::server
