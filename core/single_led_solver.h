#pragma once
// Pose from one LED and a yaw measurement (the single-LED paper, 2.D.3):
// the undistorted disc centre gives the ray to the LED, the disc's apparent
// size gives the depth along it (and, on a flat floor, so does the LED's
// height), and the yaw turns the camera-frame offset into the map frame.

#include <optional>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/solver_common.h"

namespace vlp {

struct SingleLedOptions {
  // When set, the LED's height above the floor is a second depth measurement,
  // fused with the diameter's by inverse variance.
  std::optional<FlatFloor> floor;
  // Ignore the disc's size (e.g. a partly occluded disc) and take the depth
  // from the floor alone; requires floor.
  bool use_diameter = true;
};

// `yaw` is base_link's yaw in the map at the observation's exposure instant.
// The returned pose is base_link at the frame's t_ns, moved back along
// observation.frame_to_observation. Errors: invalid camera, mount,
// observation, yaw or floor (kInvalidArgument); a disc seen edge-on, or an
// LED the floor puts below the camera (kNoSolution).
Expected<PoseFix> solve_single_led(const LedObservation& observation, const YawMeasurement& yaw,
                                   const CameraModel& camera, const Mount& mount,
                                   const SingleLedOptions& options = {});

}  // namespace vlp
