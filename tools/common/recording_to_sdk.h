#pragma once
// A recorded robot's camera, mount and yaw sources in the SDK's public
// types: what `vlp-admin replay` and the demo fleet hand the SDK when they
// stream a recording through it. Header-only because the two link different
// builds of the SDK (vlp-admin the static library, the demo the shared one
// firmware links).

#include <cstddef>

#include <vlp/types.h>

#include "core/camera_model.h"
#include "recording/recording_types.h"

namespace vlp {

inline sdk::CameraIntrinsics to_sdk(const CameraModel& c) {
  return sdk::CameraIntrinsics{c.width_px, c.height_px, c.fx_px, c.fy_px, c.cx_px, c.cy_px,
                               c.distortion, c.line_time_s, c.exposure_s};
}

inline sdk::Mount to_sdk(const Mount& mount) {
  sdk::Mount out;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) out.rotation[static_cast<std::size_t>(r * 3 + k)] = mount.rotation(r, k);
    out.translation_m[static_cast<std::size_t>(r)] = mount.translation_m(r);
  }
  return out;
}

inline sdk::YawSource to_sdk(YawSource source) {
  switch (source) {
    case YawSource::kImu: return sdk::YawSource::kImu;
    case YawSource::kImuMag: return sdk::YawSource::kImuMag;
    case YawSource::kOdom: return sdk::YawSource::kOdom;
    case YawSource::kFused: return sdk::YawSource::kFused;
  }
  return sdk::YawSource::kImu;
}

}  // namespace vlp
