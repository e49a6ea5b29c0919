#pragma once
// The offline half of a survey: every detection and the SLAM track in, the
// LED map out. Steps (docs/calibration.md):
//  1. each modulated detection gets the pose at its exposure instant and is
//     placed on the ceiling (placement.h), with a weight from its decoder
//     confidence and a placement error model (far from the image centre, a
//     height error moves the point more);
//  2. the spectrum of their frequencies gives the transmitters' frequencies
//     (frequency_peaks.h); each detection joins the nearest peak or none;
//  3. each peak's placements are split by place (spatial_clusters.h), so a
//     frequency reused by two distant LEDs gives two LEDs;
//  4. each group is merged robustly (robust_merge.h): with a known LED
//     diameter its height first, from the disc sizes, then every detection
//     is re-placed at that height and the horizontal position merged; the
//     frequency is refined from the position inliers, weighted by 1/sigma^2;
//  5. ghosts (a weak group on the spot of a stronger one: mis-decoded
//     frequencies) are dropped, the LED count (if given) enforced, and cut-off
//     lights where no LED was found reported as unseen.
// Pure function: the same inputs in any order give the same map.

#include <span>

#include "calibration/pose_track.h"
#include "calibration/survey_types.h"
#include "core/camera_model.h"
#include "core/expected.h"

namespace vlp::calibration {

// Errors (each message names the value): invalid options, camera or mount
// (kInvalidArgument); no SLAM poses (kNotFound); no detections, no
// modulated light, poses that cover none of them, or fewer LEDs than
// options.led_count (kNoSolution); a map that fails validation (kNoSolution).
Expected<SurveyResult> solve_survey(std::span<const SurveyDetection> detections, std::size_t frames,
                                    const PoseTrack& track, const CameraModel& camera, const Mount& mount,
                                    const SurveyOptions& options);

}  // namespace vlp::calibration
