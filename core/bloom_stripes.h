#pragma once
// The stripe period, centre and size of a bloomed LED: a saturated core in
// a wide, dim halo whose stripes run across the whole halo (core/
// light_bloom.h). What the uniform-disc path (disc_fit.h, chord profiles)
// cannot read: the core is clipped and spans two or three periods, the halo
// has no plateau and falls off smoothly, so neither a half-plateau edge nor
// a chord mean sees the stripes.
//
// Here each row of the halo is summed (saturated pixels as they are: a
// clipped row is still brighter in its on-stripes than in its off-stripes),
// giving s(y) * E(y): the on-fraction of the LED over the row's exposure,
// which is periodic, times the halo's row sum, which is smooth and bell-
// shaped. A first period from that profile sets a box filter one period
// long, applied twice, which leaves most of E(y). The period is then read
// from each row's level against the halo's radial profile (core/
// halo_rows.h: the pixels of one row share s but lie at different radii,
// so the halo's shape cannot take up the stripes), and only where that
// reading is no refinement of the first period (a flare that breaks the
// halo's symmetry) from p(y) / E(y) weighted by E(y)^2, which reads up to
// ~2 % off.
//
// Centre and size. The halo is the LED's image spread by a symmetric
// point-spread function, so any symmetric statistic of it is centred on the
// LED: u is the midpoint of the half-maximum crossings of the column sums
// (stripes weight whole rows, which moves no column's share), v the
// midpoint of the half-maximum crossings of E(y) (the stripes filtered
// out). The size of the halo is set by exposure and optics, not by the
// LED, so the diameter reported (the halo's extent where its stripes show,
// which duplicate merging and scoring use) carries a sigma as large as
// itself: it must not give depth. Pure functions; safe to call concurrently.

#include <optional>

#include "core/camera_model.h"
#include "core/detection.h"
#include "core/image.h"
#include "core/light_blobs.h"
#include "core/roi.h"
#include "core/stripe_decoder.h"

namespace vlp {

struct BloomConfig {
  // The halo ends where the light falls below background + max(min_level_dn,
  // level_fraction * (peak - background)): a few DN above JPEG noise.
  double level_fraction = 0.03;
  double min_level_dn = 8.0;
  // When the crop cuts the halo at that level, the level is doubled up to
  // this many times (the crop was cut from a brighter level).
  int max_level_doublings = 2;
  // Rows of the halo whose envelope is below this fraction of its maximum
  // are left out of the flattened profile (noise over a tiny envelope).
  double min_envelope_fraction = 0.05;
};

// The bloomed light around `core` (a blob of `crop` at the decoder's
// segmentation level: a saturated core, or the brightest stripe bands of a
// dim LED), or nullopt when `core` has no halo wider than itself or the
// crop cuts the halo at every level tried (the crop does not hold it: the
// caller keeps its own answer). Otherwise a Detection of kind
// kModulated (stripes found: period, frequency and sigmas set, as in
// stripe_decoder.h), kUnmodulated (a halo without periodic stripes) or
// kTooSmall (too few periods across the halo).
std::optional<Detection> decode_bloom(const GrayImageView& crop, const Blob& core, double background,
                                      const Roi& roi, const CameraModel& camera, const StripeDecoderConfig& config,
                                      const BloomConfig& bloom = {});

// The decoder's reading of a light where it has a halo: decode_bloom's
// when that is modulated and the disc path's (`disc_reading`, of `core`)
// is not, or when the disc path read a clipped core (peak at or above
// kClippedCoreDn) whose halo is at least kMinHaloOverDisc times its
// diameter: such a core holds two or three periods, clipped flat, and its
// chord profile can lock onto a harmonic. nullopt: keep the disc path's.
inline constexpr int kClippedCoreDn = 250;
inline constexpr double kMinHaloOverDisc = 2.0;
std::optional<Detection> halo_reading(const GrayImageView& crop, const Blob& core, double background, const Roi& roi,
                                      const CameraModel& camera, const StripeDecoderConfig& config,
                                      const Detection& disc_reading);

}  // namespace vlp
