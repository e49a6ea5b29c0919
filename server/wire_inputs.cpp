#include "server/wire_inputs.h"

#include <utility>

namespace vlp::server {
namespace {

CropEncoding from_wire(v1::ImageEncoding encoding) {
  switch (encoding) {
    case v1::IMAGE_ENCODING_RAW_GRAY8: return CropEncoding::kRawGray8;
    case v1::IMAGE_ENCODING_PNG: return CropEncoding::kPng;
    case v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD: return CropEncoding::kGray8SubZstd;
    default: return CropEncoding::kUnsupported;
  }
}

}  // namespace

EncodedFrame from_wire(v1::Frame&& frame) {
  EncodedFrame out;
  out.frame_id = frame.frame_id();
  out.t_ns = frame.t_ns();
  out.crops.reserve(static_cast<std::size_t>(frame.crops_size()));
  for (v1::Crop& crop : *frame.mutable_crops()) {
    EncodedCrop c;
    // SensorStreamChecks bounded the sizes and offsets by the sensor's, so
    // they fit an int.
    c.roi = Roi{static_cast<int>(crop.roi_x()), static_cast<int>(crop.roi_y()), static_cast<int>(crop.width_px()),
                static_cast<int>(crop.height_px())};
    c.encoding = from_wire(crop.encoding());
    c.bytes = std::move(*crop.mutable_data());
    out.crops.push_back(std::move(c));
  }
  return out;
}

YawSample from_wire(const v1::Yaw& yaw) { return YawSample{yaw.t_ns(), yaw.yaw_rad()}; }

OdomSample from_wire(const v1::Odometry& odometry) {
  OdomSample sample;
  sample.t_ns = odometry.t_ns();
  sample.pose_odom = Pose2{odometry.x_m(), odometry.y_m(), 0.0, odometry.yaw_rad()};
  sample.forward_speed_mps = odometry.vx_mps();
  sample.yaw_rate_rad_per_s = odometry.wz_radps();
  return sample;
}

SlamSample from_wire(const v1::SlamPose& pose) {
  return SlamSample{pose.t_ns(), Pose2{pose.x_m(), pose.y_m(), pose.z_m(), pose.yaw_rad()}};
}

}  // namespace vlp::server
