#pragma once
// What a robot's session hands its pipeline, as plain values: the wire's
// Frame, Yaw, Odometry and SlamPose are converted at the session's edge
// (server/wire_inputs.h), so that the pipelines and everything below them
// see no v1:: type and replay, tests and the server feed them alike.
//
// A frame's crops stay encoded here: the I/O thread only moves the bytes,
// the worker pool decodes them (server/crop_decoding.h).

#include <cstdint>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/roi.h"

namespace vlp::server {

enum class CropEncoding {
  kRawGray8,      // width * height bytes, row after row
  kPng,           // a PNG file
  kGray8SubZstd,  // codec/zstd_gray8.h
  kUnsupported,   // a value this build does not know
};

struct EncodedCrop {
  Roi roi;  // where the crop lies in the sensor frame, and its declared size
  CropEncoding encoding = CropEncoding::kUnsupported;
  std::string bytes;
};

struct EncodedFrame {
  std::uint64_t frame_id = 0;
  TimeNs t_ns = 0;  // start of exposure of sensor row 0
  std::vector<EncodedCrop> crops;
};

// base_link in map as the robot's own SLAM estimated it (survey sessions).
struct SlamSample {
  TimeNs t_ns = 0;
  Pose2 base_link_in_map;
};

}  // namespace vlp::server
