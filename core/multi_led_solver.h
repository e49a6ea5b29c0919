#pragma once
// Pose (x, y, z and yaw) from two or more LEDs in one frame, by
// Levenberg-Marquardt on the whitened reprojection errors of every disc
// centre and diameter. The yaw comes from the LEDs, so a yaw sensor is only
// a prior here, and comparing the two checks (and lets a caller correct) it.

#include <optional>
#include <span>

#include "core/camera_model.h"
#include "core/expected.h"
#include "core/solver_common.h"

namespace vlp {

// More LEDs than this in one frame is not a real view but a bad input.
inline constexpr std::size_t kMaxObservationsPerFrame = 64;

struct MultiLedOptions {
  // base_link's height on a flat floor, as a residual on z.
  std::optional<FlatFloor> floor;
  // Include the diameter residuals (they carry most of the depth information
  // when the LEDs are close together in the image).
  bool use_diameters = true;
  int max_iterations = 30;
  // Stop when the update is below this (metres and radians alike).
  double step_tolerance = 1e-12;
};

// `yaw_prior` is base_link's yaw in the map at the frame's t_ns. Initialised
// by a closed-form fit of the horizontal LED offsets (each depth from its
// disc's size), so no yaw is needed. Errors: fewer than 2 or more than
// kMaxObservationsPerFrame observations, any invalid input
// (kInvalidArgument, naming the LED); LEDs that leave the pose undetermined,
// e.g. all at one horizontal position with no yaw prior, or a solution with
// an LED behind the camera (kNoSolution). Reaching max_iterations is not an
// error: chi_square (with chi_square_tail_probability) says whether the
// answer fits the measurements, which is how a caller rejects a wrong
// association.
Expected<PoseFix> solve_multi_led(std::span<const LedObservation> observations,
                                  const std::optional<YawMeasurement>& yaw_prior, const CameraModel& camera,
                                  const Mount& mount, const MultiLedOptions& options = {});

}  // namespace vlp
