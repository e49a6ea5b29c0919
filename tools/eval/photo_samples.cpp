#include "tools/eval/photo_samples.h"

namespace vlp::eval {
namespace {

constexpr double kInchM = 0.0254;

// The rig's LED size is not published. The decoder gives a bloomed LED's
// size no weight (core/bloom_stripes.h), so this only places the multi-LED
// solver's first guess near the rig's height (a ~100 px halo at 2.46 m).
constexpr double kTestRigLedDiameterM = 0.045;
// chandelier0's diffused bulbs: ~78 px at 10.97 m (notes.txt) is ~15 cm.
constexpr double kChandelierBulbDiameterM = 0.15;

Led led(std::uint32_t id, double frequency_hz, double x_m, double y_m, double z_m, double diameter_m) {
  Led l;
  l.id = id;
  l.frequency_hz = frequency_hz;
  l.position_m = Eigen::Vector3d(x_m, kRoomMirrorY * y_m, z_m);
  l.diameter_m = diameter_m;
  return l;
}

}  // namespace

std::vector<PhotoRoom> photo_rooms() {
  // test_rig.py: w = 28 in, l = 29 in; LEDs at (+-w/2, +-l/2) and the
  // centre, 246 cm above the phone.
  const double hw = 0.5 * 28.0 * kInchM, hl = 0.5 * 29.0 * kInchM, z = 2.46;
  PhotoRoom rig;
  rig.name = "test_rig";
  rig.map.building = "luxapose-test-rig";
  rig.map.leds = {led(1, 2000.0, -hw, hl, z, kTestRigLedDiameterM), led(2, 2500.0, hw, hl, z, kTestRigLedDiameterM),
                  led(3, 3000.0, hw, -hl, z, kTestRigLedDiameterM), led(4, 3500.0, -hw, -hl, z, kTestRigLedDiameterM),
                  led(5, 4000.0, 0.0, 0.0, z, kTestRigLedDiameterM)};
  rig.floor_z_m = 0.0;

  // chandelier0.py (inches), all at z 0; the phone is below (notes.txt).
  PhotoRoom chandelier;
  chandelier.name = "chandelier0";
  chandelier.map.building = "luxapose-chandelier0";
  const double d = kChandelierBulbDiameterM;
  chandelier.map.leds = {led(1, 2000.0, 31.75 * kInchM, -19.25 * kInchM, 0.0, d),
                         led(2, 3000.0, 6.25 * kInchM, 28.50 * kInchM, 0.0, d),
                         led(3, 4000.0, -7.00 * kInchM, -9.00 * kInchM, 0.0, d),
                         led(4, 5000.0, -42.00 * kInchM, -13.00 * kInchM, 0.0, d)};
  return {rig, chandelier};
}

const PhotoRoom* find_photo_room(const std::vector<PhotoRoom>& rooms, const std::string& name) {
  for (const PhotoRoom& r : rooms)
    if (r.name == name) return &r;
  return nullptr;
}

std::vector<PhotoSample> photo_samples() {
  return {
      // The file name is the phone's position in the rig, cm (run.py reads it so).
      PhotoSample{"samples/x_0_y_1.27.jpg", "test_rig", Eigen::Vector2d(0.0, kRoomMirrorY * 0.0127),
                  "phone at x 0, y 1.27 cm (file name)", 3.7},
      PhotoSample{"samples/small_blob.jpg", "test_rig", std::nullopt, "pose not given", std::nullopt},
      PhotoSample{"samples/2014-02-27--18-15-03-62.jpg", "test_rig", std::nullopt, "pose not given", std::nullopt},
      PhotoSample{"samples/2014-02-27--18-16-34-97.jpg", "test_rig", std::nullopt, "pose not given", std::nullopt},
      PhotoSample{"samples/chandelier0/2013-05-11--02-08-21-25.jpg", "chandelier0", std::nullopt,
                  "notes.txt: x ~-1..-2 m, y ~+0.5..1.5 m, 10.97 m below", std::nullopt},
      PhotoSample{"samples/chandelier0/2013-05-11--02-23-04-38.jpg", "chandelier0", std::nullopt,
                  "notes.txt: x -10.97 m, y ~+0.5..1.5 m, z -2.13 m (oblique)", std::nullopt},
  };
}

CameraModel lumia_1020_camera() {
  CameraModel c;
  c.width_px = kLumiaWidthPx;
  c.height_px = kLumiaHeightPx;
  c.fx_px = kLumiaFocalPx;
  c.fy_px = kLumiaFocalPx;
  c.cx_px = 0.5 * (kLumiaWidthPx - 1);
  c.cy_px = 0.5 * (kLumiaHeightPx - 1);
  c.line_time_s = kLumiaLineTimeS;
  c.exposure_s = kLumiaExposureS;
  return c;
}

}  // namespace vlp::eval
