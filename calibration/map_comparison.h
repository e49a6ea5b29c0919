#pragma once
// How good a surveyed map is against a reference (a hand-measured map, or
// the simulator's truth): LEDs matched by frequency and then by position,
// each LED's position error after the best rigid alignment of the two map
// frames, and the error of every inter-LED distance (the calibration
// paper's Fig. 10 measure, which needs no alignment at all). Pure function.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "calibration/rigid_alignment.h"
#include "core/expected.h"
#include "core/led_map.h"

namespace vlp::calibration {

struct ComparisonOptions {
  // A surveyed LED can only be a reference LED within this frequency.
  double frequency_tolerance_hz = 30.0;
  // After alignment, a match further apart than this is refused (a reused
  // frequency matched to the wrong LED of the pair).
  double max_match_distance_m = 1.0;
  AlignmentKind alignment = AlignmentKind::kPlanar;
};

struct LedMatch {
  std::uint32_t survey_id = 0;
  std::uint32_t reference_id = 0;
  double survey_frequency_hz = 0.0;
  double frequency_error_hz = 0.0;                           // survey - reference
  Eigen::Vector3d aligned_survey_m = Eigen::Vector3d::Zero();  // in the reference frame
  Eigen::Vector3d reference_m = Eigen::Vector3d::Zero();
  double horizontal_error_m = 0.0;
  double vertical_error_m = 0.0;  // aligned survey z - reference z
};

struct DistanceError {
  std::uint32_t reference_a = 0, reference_b = 0;
  double reference_m = 0.0;  // horizontal distance in the reference map
  double survey_m = 0.0;     // between the matched surveyed LEDs
  double error_m = 0.0;      // survey - reference
};

struct ErrorSummary {
  std::size_t count = 0;
  double mean_abs = 0.0;
  double rms = 0.0;
  double max_abs = 0.0;
};
ErrorSummary summarize(const std::vector<double>& errors);

struct MapComparison {
  std::vector<LedMatch> matches;  // by reference id
  std::vector<std::uint32_t> unmatched_survey_ids;     // invented, or with a wrong frequency
  std::vector<std::uint32_t> unmatched_reference_ids;  // missed
  RigidTransform survey_to_reference;
  // False when too few LEDs matched to align: errors are then in the
  // frames as given (the two maps assumed to share one).
  bool aligned = false;
  std::vector<DistanceError> distances;  // every pair of matched LEDs
  ErrorSummary position_error_m;         // horizontal, after alignment
  ErrorSummary vertical_error_m;
  ErrorSummary distance_error_m;
  ErrorSummary frequency_error_hz;
};

// Errors: an empty map on either side, or bad options.
Expected<MapComparison> compare_maps(const LedMap& survey, const LedMap& reference,
                                     const ComparisonOptions& options = {});

}  // namespace vlp::calibration
