#pragma once
// The load generator's pre-rendered material: the simulator's `grid`
// scenario (three LEDs, a robot standing at several stops with one LED fully
// in view) rendered once at start, its lights cropped by the ROI extractor
// with the defaults the SDK runs on board (so the crops are as large as a
// robot's) and encoded once (PNG or zstd, at the SDK's default levels), then reused for every frame of every
// simulated robot. A robot stands
// at one stop, so its yaw stream is that stop's true yaw and the server
// solves its crops into the stop's true position.
//
// Thread safety: immutable after prepare_scene().

#include <cstdint>
#include <vector>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "core/pose.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::loadgen {

struct PreparedStop {
  Pose2 truth;                  // base_link in map
  std::vector<v1::Crop> crops;  // encoded crops of the LEDs in view
};

struct PreparedScene {
  CameraModel camera;
  Mount mount;
  LedMap map;
  std::vector<PreparedStop> stops;
  std::size_t crop_bytes = 0;  // mean encoded crop bytes per frame
};

// Renders `stops` stops (1..65) of the grid scenario, its crops encoded as
// `encoding` (IMAGE_ENCODING_PNG or IMAGE_ENCODING_GRAY8_SUB_ZSTD).
Expected<PreparedScene> prepare_scene(int stops, std::uint64_t seed, v1::ImageEncoding encoding);

}  // namespace vlp::loadgen
