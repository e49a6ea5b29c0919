#pragma once
// The Luxapose project's rolling-shutter LED photos (github lab11/
// vlc-localization, folder processing/): which photos, which room each was
// taken in, the phone's camera, and what is known of where the phone was.
// The photos carry no licence: they are read from a folder the user fetched
// and never stored in this repository. What is written here are the rooms'
// and the camera's published constants (processing/rooms/*.py,
// processing/phones/cameras/lumia_1020_back.py) and the photos' names.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/led_map.h"

namespace vlp::eval {

// Lumia 1020 back camera (lumia_1020_back.py): rolling_shutter_r = 1/47540 s
// per row, Zf = 5620 px; the sensor delivers 7712x4352 (landscape, sensor
// rows along the long side: the stripes run along it).
inline constexpr int kLumiaWidthPx = 7712;
inline constexpr int kLumiaHeightPx = 4352;
inline constexpr double kLumiaFocalPx = 5620.0;
inline constexpr double kLumiaLineTimeS = 1.0 / 47540.0;
// Not in the constants or the files' metadata we read; it only shifts the
// frame's time stamps (row_mid_exposure_s), which a still photo does not use.
inline constexpr double kLumiaExposureS = 1e-4;

struct PhotoRoom {
  std::string name;  // "test_rig", "chandelier0"
  LedMap map;
  // The phone lay on a floor at this height (map frame); nullopt: unknown
  // (a hand-held phone), the height is solved from the LEDs.
  std::optional<double> floor_z_m;
};

// The rooms' files give the LEDs in a frame that is the mirror image of a
// right-handed one with z up: seen by the phone, the test rig's LEDs go
// round 2500, 3000, 3500, 2000 Hz counter-clockwise, on the file's axes
// 2500, 2000, 3500, 3000 (Luxapose's solver uses distances only, which a
// mirror keeps). y is negated, for the LEDs and for the phone's position.
inline constexpr double kRoomMirrorY = -1.0;

struct PhotoSample {
  std::string file;  // relative to the fetched processing/ folder
  std::string room;
  // Where the phone was (map frame, metres) when the room or the file name
  // says so precisely; nullopt when it is not known (or only roughly).
  std::optional<Eigen::Vector2d> truth_xy_m;
  std::string notes;  // what is known about the pose, for the table
  // The Luxapose pipeline's own position error on this photo, cm (issue 12).
  std::optional<double> luxapose_error_cm;
};

// test_rig.py (transmitters_from_zero_in_cm: 5 LEDs 246 cm above the
// phone, 2000-4000 Hz) and chandelier0.py (4 LEDs, 2000-5000 Hz, at z 0).
std::vector<PhotoRoom> photo_rooms();
const PhotoRoom* find_photo_room(const std::vector<PhotoRoom>& rooms, const std::string& name);

// The six photos of issue 12: four of the test rig, two of chandelier0.
std::vector<PhotoSample> photo_samples();

// The Lumia 1020 as recording.json states it: pinhole, principal point at
// the centre, no distortion (the constants have none).
CameraModel lumia_1020_camera();

}  // namespace vlp::eval
