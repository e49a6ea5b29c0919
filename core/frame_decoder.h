#pragma once
// Server side: every crop of one frame -> the lights in that frame, decoded,
// identified against the map and time-stamped with the instant their rows
// were exposed (rolling shutter, issue 2 item 6d). The server's worker pool
// calls decode_frame for many robots at once; the robot's localizer then
// takes the FrameObservation in order.
//
// Pure function of its arguments: safe to call concurrently, as long as the
// crops' pixels and the map outlive the call.

#include <cstddef>
#include <optional>
#include <vector>

#include "core/camera_model.h"
#include "core/detection.h"
#include "core/expected.h"
#include "core/image.h"
#include "core/led_identifier.h"
#include "core/led_map.h"
#include "core/pose.h"
#include "core/roi.h"
#include "core/stripe_decoder.h"

namespace vlp {

// Crops of one frame (a full frame is one crop at 0,0).
inline constexpr std::size_t kMaxCropsPerFrame = 64;
// Lights kept per frame after merging duplicates.
inline constexpr std::size_t kMaxLightsPerFrame = 64;

struct FrameCrop {
  GrayImageView pixels;
  Roi roi;  // where the crop lies in the full sensor frame; size = pixels'
};

struct FrameCrops {
  TimeNs t_ns = 0;  // start of exposure of sensor row 0
  std::vector<FrameCrop> crops;
};

struct FrameDecoderConfig {
  StripeDecoderConfig decoder;
  IdentifierConfig identifier;
  // Two detections whose centres are closer than this fraction of the larger
  // diameter are one light seen by two overlapping crops.
  double duplicate_distance_fraction = 0.5;
};

struct DecodedLight {
  Detection detection;                      // led_id set only when id_outcome == kMatched
  IdOutcome id_outcome = IdOutcome::kNoMatch;  // kNoMatch for every non-modulated light
  // frame t_ns + camera.row_mid_exposure_s(v_px): when this light was seen.
  TimeNs exposure_t_ns = 0;
  std::size_t crop_index = 0;  // which crop it came from (after merging: the kept one)
};

struct CropError {
  std::size_t crop_index = 0;
  Error error;
};

struct FrameObservation {
  TimeNs t_ns = 0;
  std::vector<DecodedLight> lights;
  // A crop the decoder refused (wrong size, outside the sensor, ...): the
  // frame's other crops still count.
  std::vector<CropError> crop_errors;
};

// Decodes every crop, merges duplicates (keeping the more complete, more
// confident detection), identifies modulated lights against `map` (nullptr:
// no map, no ids) and refuses an id that two different lights of the frame
// claim. Errors: more than kMaxCropsPerFrame crops (kLimitExceeded) or an
// invalid camera (kInvalidArgument).
Expected<FrameObservation> decode_frame(const FrameCrops& frame, const CameraModel& camera, const LedMap* map,
                                        const FrameDecoderConfig& config = {},
                                        const std::optional<PositionHint>& hint = std::nullopt);

// The part of decode_frame after the decoder, for callers that already hold
// detections (tests, recordings of detections): merge, identify, time-stamp.
FrameObservation assemble_frame(TimeNs t_ns, std::vector<DecodedLight> lights, const CameraModel& camera,
                                const LedMap* map, const FrameDecoderConfig& config = {},
                                const std::optional<PositionHint>& hint = std::nullopt);

}  // namespace vlp
