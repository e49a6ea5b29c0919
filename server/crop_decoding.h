#pragma once
// A Frame's crops -> 8-bit pixels for the frame decoder. Runs on the worker
// pool. sensor_checks.h has already checked the declared sizes and the PNG
// headers on the I/O thread; this decodes with the same pixel limit again
// (the PNG decoder checks its own header before allocating) and insists the
// decoded size is the declared one.
//
// Thread safety: pure functions.

#include <cstdint>
#include <variant>
#include <vector>

#include "core/frame_decoder.h"
#include "core/image.h"
#include "server/client_message.h"

namespace vlp::server {

struct DecodedCrops {
  std::vector<GrayImage> images;  // owns the pixels FrameCrops views
  FrameCrops frame;
};

std::variant<DecodedCrops, Refusal> decode_crops(const v1::Frame& frame, std::uint32_t max_crop_pixels);

}  // namespace vlp::server
