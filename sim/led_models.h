#pragma once
// How two kinds of real LED look to a rolling-shutter camera, measured on
// the Luxapose project's photos (Lumia 1020, f = 5620 px, 1/47540 s per row,
// full 7712x4352 frames; the photos themselves are not in this repository,
// see docs/evaluation.md). The bare LED's halo is the camera's (its point-
// spread function, in micrometres on the sensor); the bulb's glow is the
// bulb's (an angle: pixels over the focal length). Either way the models
// serve any simulated camera.

#include "sim/frame_renderer.h"
#include "sim/light_source.h"

namespace vlp::sim {

// A bare LED (the Luxapose test rig, 246 cm above the phone): a saturated
// core inside a wide, dim halo that carries the stripes. The halo is the
// camera's point-spread function, not the LED's: its wide wing (frame_
// renderer.h PsfWing), fixed on the sensor, holding the light the emitter's
// image brings. Measured along the bright stripe row through each of
// x_0_y_1.27.jpg's five LEDs: 101-167 DN at 20 px from the centre, 11-30 at
// 40 px, 5-13 at 50 px, an exponential of 1/e length 10 px that would be
// ~800 DN at the centre; saturated over 5-28 px; above 8 DN over a diameter
// of 83-113 px. The emitter is 5 mm, 11.4 px there (radius R = 5.7 px).
//
// The wing's length, 10 px of the phone's 1.12 um pixels, is 11.2 um on the
// sensor: a phone-class module (lens and sensor stack) of the same pixel
// pitch has it in the same pixels, whatever its focal length.
inline constexpr double kPhonePixelPitchUm = 1.12;
inline constexpr double kPhonePsfWingLengthUm = 11.2;
// Through a saturated core only the wing's level is seen, the product of
// the fraction of the light it spreads and the emitter's own level: with
// R = 5.7 px and l = 10 px, 800 DN at the centre is fraction * level =
// 800 / (R^2 / (2 l^2) (2 l / R) I1(R / l)) = 4700 DN. A phone lens's
// veiling glare is some per cent; 10 % is taken, which puts the emitter
// at 47000 DN, 180x full scale: a bare LED at an exposure that suits the
// room.
inline constexpr double kPhonePsfWingFraction = 0.1;
inline constexpr double kBareLedEmitterDiameterM = 0.005;
inline constexpr double kBareLedPeakDn = 47000.0;
// At the exposure the photos were taken with (the Luxapose app's shortest,
// 1/16000 s; its README: nothing over 1/8000 s works).
inline constexpr double kPhotosExposureS = 1.0 / 16000.0;

// The wing of a phone-class module with pixels of `pixel_pitch_um`.
inline PsfWing phone_class_psf_wing(double pixel_pitch_um) {
  return PsfWing{kPhonePsfWingFraction, kPhonePsfWingLengthUm / pixel_pitch_um};
}

// A diffused bulb (chandelier0, 10.97 m below, notes.txt): a uniform disc,
// ~78 px across (15 cm at that distance), its plateau 129-151 DN along the
// bright rows (not saturated), its edge 3-4 px wide, and outside it a faint
// glow of 7-12 DN (about 7 % of the plateau) over some 20 px (3.6 mrad).
inline constexpr double kDiffusedBulbDiameterM = 0.15;
inline constexpr double kDiffusedBulbPeakDn = 140.0;
inline constexpr Halo kDiffusedBulbHalo{0.07, 20.0 / 5620.0};
// The edge, as the renderer's edge_width_px at the photos' focal length.
inline constexpr double kDiffusedBulbEdgeRad = 3.5 / 5620.0;

}  // namespace vlp::sim
