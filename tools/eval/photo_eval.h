#pragma once
// vlp-eval --photos DIR: real rolling-shutter photos (photo_samples.h) as
// recordings of our format, replayed with the project's own code
// (tools/replay/replay.h, what vlp-replay runs) and scored.
//
// Per photo: the JPEG (the phone's 4:2:0 colour, read as its luma) turned
// to the sensor's landscape orientation (rows along the long side, as the
// rolling shutter reads them; portrait files are turned back), written as
// one full-frame PNG under WORKDIR/<photo>/ with recording.json (the
// phone's camera), map.json (the room) and yaw.csv. The photos come with no
// yaw: a first replay identifies the LEDs, their image offsets fitted to
// the map's (a 2-D rotation, as an upward camera sees the ceiling) give the
// phone's yaw, yaw.csv is written with it and the recording is replayed
// again. The multi-LED solver estimates yaw itself; the prior only keeps it
// in the right basin.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/expected.h"
#include "tools/eval/photo_samples.h"
#include "tools/replay/replay.h"

namespace vlp::eval {

struct PhotoEvalOptions {
  std::filesystem::path photos_dir;  // the fetched processing/ folder
  std::filesystem::path workdir;     // recordings go to workdir/<photo stem>/
  replay::ReplayOptions replay;
  // The rooms' frequencies are nominal, and their LEDs run up to about 1 %
  // off them (the two chandelier0 photos agree with each other within 10 Hz
  // at 5053 and 3040 Hz): a tolerance under half the rooms' smallest
  // spacing (500 Hz) still cannot confuse two LEDs.
  double identifier_tolerance_hz = 150.0;
};

struct PhotoLed {
  std::uint32_t led_id = 0;
  double nominal_hz = 0.0;
  double decoded_hz = 0.0;
  double u_px = 0.0;
  double v_px = 0.0;
  double diameter_px = 0.0;
  // Distance from where the pose (truth, else the fix) projects this LED.
  std::optional<double> reprojection_px;
};

struct PhotoResult {
  PhotoSample sample;
  std::string error;  // why the photo was not evaluated (missing file, ...)
  std::size_t lights = 0;      // detections (every kind)
  std::size_t modulated = 0;   // detections with a frequency
  std::vector<PhotoLed> identified;
  // Identified LEDs out of the map's order around their centre (a wrong id
  // swaps two): needs no pose, so it holds for a tilted phone too.
  std::size_t wrong_ids = 0;
  // Map LEDs whose halo lies fully on the sensor, from the truth pose (the
  // file name's position and the fitted yaw) or else the fix; nullopt when
  // neither is known.
  std::optional<std::size_t> leds_in_view;
  std::optional<double> yaw_deg;        // fitted from the first replay
  std::optional<double> yaw_fit_rms_px; // of the image-to-map fit
  std::optional<PositionRow> fix;       // the replay's VLP fix
  std::optional<double> position_error_cm;  // horizontal, against truth_xy_m
  std::filesystem::path recording_dir;
  double replay_s = 0.0;
};

// Evaluates every sample of photo_samples() found under options.photos_dir.
// A photo that is missing or does not load is reported in its result, not
// an error; errors: unusable options, a recording that cannot be written.
Expected<std::vector<PhotoResult>> run_photo_eval(const PhotoEvalOptions& options);

// The table: per photo, LEDs in view, identified, wrong, frequency error
// (decoded against the room's nominal), yaw, position and its error.
std::string format_photo_table(const std::vector<PhotoResult>& results);

// Issue 12's targets on the photos: every LED in view identified, 0 wrong
// ids, x_0_y_1.27.jpg within 3.7 cm.
struct PhotoTargets {
  bool all_identified = false;
  bool no_wrong_ids = false;
  std::optional<bool> position_within_luxapose;
};
PhotoTargets check_photo_targets(const std::vector<PhotoResult>& results);

}  // namespace vlp::eval
