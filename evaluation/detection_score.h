#pragma once
// Scores detections (detections.csv) against the map and, when truth.csv is
// there, against which LED really was where: frequency errors per LED, wrong
// ids, ids given to lights that are no LED of the system (interference), and
// how many LEDs fully in view were identified.
//
// The true LED of a detection is the map LED whose disc, projected with the
// truth pose at the detection's row exposure time, has its centre within
// match_radius_fraction of its diameter of the detection. Without truth, the
// LED is the one its id names (frequency errors only).

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <utility>
#include <vector>

#include "core/camera_model.h"
#include "core/led_map.h"
#include "evaluation/error_stats.h"
#include "evaluation/truth_track.h"
#include "recording/recording_types.h"

namespace vlp::evaluation {

struct LedFrequencyScore {
  std::uint32_t led_id = 0;
  double frequency_hz = 0.0;  // the map's
  ErrorStats abs_error_hz;    // |decoded - map| over this LED's detections
  // Frames with this LED's disc fully on the sensor, and of those the ones
  // with a detection carrying its id (with truth only).
  std::size_t fully_in_view = 0;
  std::size_t fully_in_view_identified = 0;
};

struct DetectionScore {
  bool truth_available = false;
  std::size_t detections = 0;         // rows
  std::size_t modulated = 0;          // rows with a frequency
  std::size_t with_id = 0;            // rows with an id
  std::size_t correct_ids = 0;        // id == true LED
  std::size_t wrong_ids = 0;          // id names another LED
  std::size_t ids_on_non_leds = 0;    // id given to a light that is no map LED
  std::size_t fully_in_view = 0;      // (frame, LED) pairs with the disc fully on the sensor
  std::size_t fully_in_view_identified = 0;  // ... with a detection carrying its id
  // Rows whose centre is not a finite point of the sensor (0..width-1,
  // 0..height-1) or whose diameter is not in (0, sensor width]: a decoder
  // that emits these emits garbage.
  std::size_t outside_image = 0;
  ErrorStats abs_frequency_error_hz;  // all LEDs
  // Depth error of the correctly identified detections: the camera-to-LED
  // distance the detected diameter implies (the truth distance scaled by
  // truth-projected diameter / detected diameter: an image diameter is
  // inversely proportional to the distance along its ray) minus the truth
  // distance, in cm. The bias is its signed mean.
  ErrorStats abs_depth_error_cm;
  double depth_bias_cm = 0.0;
  std::vector<LedFrequencyScore> per_led;
  // Frame times (t_ns) at which at least one LED's disc was fully on the
  // sensor, in increasing order (with truth only).
  std::vector<TimeNs> frames_with_led_fully_in_view;
};

struct DetectionScoreOptions {
  double match_radius_fraction = 0.5;
  // A disc counts as fully in view when this many pixels of margin remain
  // between its edge and every sensor edge.
  double full_view_margin_px = 2.0;
  TimeNs max_truth_outside_ns = 50'000'000;
  // Intervals [start, end) of robot time during which an LED was switched
  // off (a simulated outage): it is no light then, so neither in view nor a
  // match for a detection.
  std::map<std::uint32_t, std::vector<std::pair<TimeNs, TimeNs>>> dark_ns;
};

DetectionScore score_detections(std::span<const DetectionRow> detections, const LedMap& map,
                                const CameraModel& camera, const Mount& mount, const TruthTrack& truth,
                                std::span<const TimeNs> frame_times, const DetectionScoreOptions& options = {});

}  // namespace vlp::evaluation
