#pragma once
// One calibration draw of the simulator: how large its errors are, and what
// they alone do to the fixes. The second is the yardstick for the pipeline
// under calibration errors: each frame's LEDs are projected exactly with the
// calibration the images were rendered with and solved with the one the
// recording states, at the true yaw, with no rendering, decoding or sensor
// noise. A pipeline error well above it means some stage adds error the draw
// does not explain (or applies a calibration term wrongly).

#include <cstdint>
#include <optional>

#include "core/solver_common.h"
#include "evaluation/error_stats.h"
#include "sim/calibration_error.h"
#include "sim/scenario.h"

namespace vlp::eval {

// Sizes of a draw's errors (rendered against written).
struct CalibrationDrawSize {
  double mount_tilt_deg = 0.0;          // rotation about base_link x and y together
  double mount_tilt_x_deg = 0.0;        // signed, about base_link x
  double mount_tilt_y_deg = 0.0;        // signed, about base_link y
  double mount_yaw_deg = 0.0;           // signed, about base_link z
  double mount_shift_mm = 0.0;          // horizontal part of the translation error
  double led_shift_mm = 0.0;            // horizontal LED error, mean over the map
  double focal_length_percent = 0.0;    // signed, (rendered / written - 1) * 100
  double principal_point_px = 0.0;      // length of the principal point's shift
};

CalibrationDrawSize describe_draw(const sim::Calibration& written, const sim::Calibration& rendered);

struct ExplainedErrorOptions {
  // As the replay's localizer solves (tools/replay/replay.h defaults).
  std::optional<FlatFloor> floor = FlatFloor{0.0, 0.01};
  bool use_diameter = true;
  // Typical decoder sigmas for a 130 px disc; they only weigh the disc-size
  // depth against the floor's, which moves the answer by a millimetre or so.
  double centre_sigma_px = 0.05;
  double diameter_sigma_px = 0.1;
  double yaw_sigma_rad = 0.005;
  // An LED counts (is solved with) when its disc keeps this clear of the
  // sensor's edges, as the detection score counts "fully in view".
  double full_view_margin_px = 2.0;
};

// Horizontal error in cm, one value per frame of `spec` with an LED fully in
// view: LEDs projected with `rendered` (the calibration the images were
// made with), solved with `written` (the one the recording states).
evaluation::ErrorStats explained_error_cm(const sim::ScenarioSpec& spec, const sim::Calibration& written,
                                          const sim::Calibration& rendered,
                                          const ExplainedErrorOptions& options = {});

// The explained mean error of `draws` calibration draws (seeds first_seed,
// first_seed + 1, ...; drawn as the simulator draws them, with `params`),
// one value per draw: cheap (no rendering), so it can be run over enough
// draws to give the mean the target speaks of, not one sample of it.
evaluation::ErrorStats explained_over_draws_cm(const sim::ScenarioSpec& spec,
                                               const sim::CalibrationErrorParams& params, std::uint64_t first_seed,
                                               int draws, const ExplainedErrorOptions& options = {});

}  // namespace vlp::eval
