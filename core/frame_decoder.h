#pragma once
// Server side: every crop of one frame -> the lights in that frame, decoded,
// identified against the map and time-stamped with the instant their rows
// were exposed (rolling shutter, issue 2 item 6d). Two steps:
//
//   decode_lights   pixels -> lights (centre, size, frequency); the costly,
//                   parallel part, which needs nothing of the robot's state.
//   assemble_frame  lights -> one observation: duplicates of overlapping
//                   crops merged, frequencies identified against the map
//                   (near the robot's last fix), exposure instants stamped.
//
// Every positioning path (server, vlp-replay, the demo) runs decode_lights
// wherever it likes and hands the lights to the robot's RobotLocalizer,
// which assembles them in frame order with its own hint; decode_frame runs
// both for callers without a robot (surveys, tests).
//
// Pure functions of their arguments: safe to call concurrently, as long as
// the crops' pixels and the map outlive the call.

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

struct LightAssemblyConfig {
  IdentifierConfig identifier;
  // Two detections whose centres are closer than this fraction of the larger
  // diameter are one light seen by two overlapping crops.
  double duplicate_distance_fraction = 0.5;
};

struct FrameDecoderConfig {
  StripeDecoderConfig decoder;
  LightAssemblyConfig assembly;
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

// What decode_lights found in one frame: every light of every crop, not yet
// merged or identified.
struct FrameLights {
  TimeNs t_ns = 0;
  std::vector<DecodedLight> lights;  // at most kMaxCropsPerFrame * kMaxLightsPerCrop
  std::vector<CropError> crop_errors;
};

struct FrameObservation {
  TimeNs t_ns = 0;
  std::vector<DecodedLight> lights;
  // A crop the decoder refused (wrong size, outside the sensor, ...): the
  // frame's other crops still count.
  std::vector<CropError> crop_errors;
};

// Decodes every crop. A crop the decoder refuses is a CropError; the others
// still count. Errors: more than kMaxCropsPerFrame crops (kLimitExceeded)
// or an invalid camera (kInvalidArgument).
Expected<FrameLights> decode_lights(const FrameCrops& frame, const CameraModel& camera,
                                    const StripeDecoderConfig& config = {});

// Merges duplicates (keeping the more complete, more confident detection),
// identifies modulated lights against `map` (nullptr: no map, no ids),
// refuses an id that two different lights of the frame claim, and stamps
// each light's exposure instant. The crop errors pass through.
FrameObservation assemble_frame(FrameLights lights, const CameraModel& camera, const LedMap* map,
                                const LightAssemblyConfig& config = {},
                                const std::optional<PositionHint>& hint = std::nullopt);

// decode_lights then assemble_frame, for callers that hold no robot state.
Expected<FrameObservation> decode_frame(const FrameCrops& frame, const CameraModel& camera, const LedMap* map,
                                        const FrameDecoderConfig& config = {},
                                        const std::optional<PositionHint>& hint = std::nullopt);

}  // namespace vlp
