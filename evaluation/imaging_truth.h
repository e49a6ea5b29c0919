#pragma once
// Where the LEDs were really imaged. A simulated recording made with
// calibration errors states one calibration (recording.json's camera and
// mount, map.json) and was rendered with another, which vlp-sim keeps in
// recording.json under "simulator"."rendered" (camera, mount, leds). Whether
// a disc lay fully on the sensor, and which LED a detection saw, follow the
// rendered calibration: scored with the stated one, a 0.8 degree mount tilt
// would move every projected disc by 30 px and count discs cut by the edge
// as fully in view.

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "core/camera_model.h"
#include "core/pose.h"
#include "core/expected.h"
#include "core/led_map.h"
#include "recording/recording_types.h"

namespace vlp::evaluation {

struct ImagingTruth {
  CameraModel camera;
  Mount mount;
  LedMap map;
  bool rendered = false;  // from "simulator"."rendered", not the stated calibration
  // LED outages (robot time) from the rendered LEDs' "outages_s", seconds
  // after "simulator"."start_ns".
  std::map<std::uint32_t, std::vector<std::pair<TimeNs, TimeNs>>> dark_ns;
};

// The rendered calibration when the recording carries one, else the stated
// camera, mount and map (which must be there). Errors: no map, or a
// "rendered" key that does not parse as the recording format's camera,
// mount and map LEDs (the message names the field).
Expected<ImagingTruth> imaging_truth(const Recording& recording);

}  // namespace vlp::evaluation
