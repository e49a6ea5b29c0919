#pragma once
// The values a survey is built from and the values it produces: detections
// with their exposure instants in, the LED map with per-LED statistics, the
// placements behind it (for the picture) and what went wrong out.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calibration/frequency_peaks.h"
#include "calibration/pose_track.h"
#include "core/detection.h"
#include "core/led_map.h"
#include "core/pose.h"

namespace vlp::calibration {

// One light in one frame, as the survey keeps it.
struct SurveyDetection {
  TimeNs frame_t_ns = 0;     // start of exposure of sensor row 0
  TimeNs exposure_t_ns = 0;  // frame_t_ns + camera.row_mid_exposure_s(v_px)
  Detection detection;
};

// How a survey is turned into a map. Exactly one of ceiling_height_m and
// led_diameter_m must be set: the first places every LED at that height and
// estimates each one's diameter from its disc's size; the second estimates
// each LED's height from the disc's size.
struct SurveyOptions {
  std::string building;  // required: the map file names its building
  std::optional<double> ceiling_height_m;  // LED disc centres' z in the map frame
  std::optional<double> led_diameter_m;
  // The number of LEDs the building has, if known: more found ones are cut
  // to the best-supported, fewer is an error that names what is missing.
  std::optional<std::size_t> led_count;

  // Peak finding; line_time_s is taken from the camera.
  PeakFinderConfig peaks;
  // Placements of one frequency closer than this are one LED.
  double link_distance_m = 0.75;
  // Two LED discs cannot hang closer than this: the weaker of two such
  // candidates is a ghost (mis-decoded frequency) of the stronger.
  double min_led_separation_m = 0.3;
  std::size_t min_led_detections = 5;
  // Error model behind each placement's weight (1-sigma): SLAM position and
  // yaw, and how far an LED may hang from the height used to place it. The
  // last makes detections far from the image centre count less.
  double pose_sigma_m = 0.015;
  double yaw_sigma_rad = 0.0087;
  double height_sigma_m = 0.03;
  // Detections with lower decoder confidence are not used.
  double min_confidence = 0.05;
  // The surveyed map is validated with these before it is returned.
  MapValidationOptions validation;
};

// Checks ranges and the ceiling-height / LED-diameter choice.
Status validate(const SurveyOptions& options);

// One surveyed LED with the statistics that say how far to trust it.
struct SurveyedLed {
  Led led;
  std::size_t detections = 0;  // assigned to it by frequency and place
  std::size_t inliers = 0;     // used in the merged position
  double spread_m = 0.0;       // RMS horizontal distance of inliers from it
  double position_sigma_m = 0.0;     // standard error of the merged position
  double frequency_spread_hz = 0.0;  // robust sigma of its detections' frequencies
  double frequency_sigma_hz = 0.0;   // standard error of the refined frequency
  bool z_estimated = false;          // z from disc sizes (else the given height)
  double z_spread_m = 0.0;           // robust sigma of the per-detection heights
  bool diameter_estimated = false;   // diameter from disc sizes (else the given one)
};

// Where one detection was placed and what became of it.
struct PlacedDetection {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  LightKind kind = LightKind::kModulated;
  double frequency_hz = 0.0;
  int led = -1;         // index into SurveyResult::leds, -1 for none
  bool inlier = false;  // used in that LED's merged position
};

// A light seen only cut off (or too small) where no LED was found: it is
// missing from the map, and the robot should drive right under it.
struct UnseenLight {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  std::size_t detections = 0;
};

struct SurveyCounts {
  std::size_t frames = 0;
  std::size_t detections = 0;  // lights of every kind
  std::size_t modulated = 0;
  std::size_t cut_off = 0;     // kCutOff or kTooSmall
  std::size_t unmodulated = 0;
  std::size_t low_confidence = 0;
  std::size_t without_pose = 0;  // modulated, exposure outside the SLAM track
  std::size_t not_placeable = 0; // modulated, geometry gave no point
  std::size_t placed = 0;        // modulated and placed
  std::size_t frequency_outliers = 0;  // placed, near no spectral peak
  std::size_t unclustered = 0;   // in a peak, but in a group too small or a ghost
  std::size_t used = 0;          // inliers of some LED
};

struct SurveyResult {
  LedMap map;  // ids 1..N by increasing frequency
  std::vector<SurveyedLed> leds;  // leds[i].led == map.leds[i]
  std::vector<FrequencyPeak> peaks;
  std::vector<PlacedDetection> placements;
  std::vector<TimedPose> trajectory;
  std::vector<UnseenLight> unseen_lights;
  SurveyCounts counts;
  std::vector<std::string> warnings;  // for a person to read before uploading
};

// What a survey in progress has seen (vlp-admin survey status).
struct SurveyStatus {
  std::size_t frames = 0;
  std::size_t detections = 0;
  std::size_t modulated = 0;
  std::size_t modulated_with_pose = 0;  // coverage: placeable so far
  std::size_t poses = 0;
  TimeNs first_frame_t_ns = 0, last_frame_t_ns = 0;
  TimeNs first_pose_t_ns = 0, last_pose_t_ns = 0;
  // Distinct frequencies so far (spectral peaks, not yet split by place).
  std::vector<double> frequencies_hz;
};

}  // namespace vlp::calibration
