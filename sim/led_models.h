#pragma once
// How two kinds of real LED look to a rolling-shutter camera, measured on
// the Luxapose project's photos (Lumia 1020, f = 5620 px, 1/47540 s per row,
// full 7712x4352 frames; the photos themselves are not in this repository,
// see docs/evaluation.md). Angles are pixels over the focal length, so the
// models serve any simulated camera.

#include "sim/light_source.h"

namespace vlp::sim {

// A bare LED (the Luxapose test rig, 246 cm above the phone): a saturated
// core inside a wide, dim halo that carries the stripes. Measured along the
// bright stripe row through each core of x_0_y_1.27.jpg: the level falls
// exponentially from the core, ~104 DN at 20 px from the centre, ~13 at
// 40 px, ~4 at 52 px (1/e length 9.6-10 px); the saturated plateau is
// 22-28 px wide; the halo stays above 8 DN over a diameter of 83-113 px.
// An emitter of 5 mm (11 px there) at 600 DN (2.4x full scale) whose level
// falls with a 10 px (1.78 mrad) length from its outline gives a 28 px core
// and a 97 px halo at 8 DN.
inline constexpr double kBareLedEmitterDiameterM = 0.005;
inline constexpr double kBareLedPeakDn = 600.0;
inline constexpr Halo kBareLedHalo{1.0, 10.0 / 5620.0};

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
