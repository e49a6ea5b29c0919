#pragma once
// A frame's encoded crops -> 8-bit pixels for the frame decoder. Runs on the
// worker pool. SensorStreamChecks has already checked the declared sizes and
// the PNG headers on the I/O thread; this decodes with the same pixel limit
// again (the decoders check their own headers before allocating) and
// insists the decoded size is the declared one.
//
// Errors name the crop: kLimitExceeded for a crop over max_crop_pixels,
// kParseError for bytes that are no image of the declared size or encoding.
//
// Thread safety: pure functions.

#include <cstdint>
#include <vector>

#include "core/expected.h"
#include "core/frame_decoder.h"
#include "core/image.h"
#include "server/robot_inputs.h"

namespace vlp::server {

struct DecodedCrops {
  std::vector<GrayImage> images;  // owns the pixels FrameCrops views
  FrameCrops frame;
};

Expected<DecodedCrops> decode_crops(const EncodedFrame& frame, std::uint32_t max_crop_pixels);

}  // namespace vlp::server
