#pragma once
// The stripe level of each row of a bloomed light, free of the halo's shape.
//
// A halo is the LED's light spread by the lens's point-spread function, so
// it is radially symmetric about the LED; the rolling shutter scales each
// row of it by the LED's on-fraction over that row's exposure:
//     I(x, y) - background = s(y) g(r),   r = |(x, y) - centre|.
// Summed over a row that is s(y) E(y), E the halo's row sums, and the
// period of s is what identifies the LED. Dividing the row sums by a
// smoothed E cannot recover s well: a halo's row sums fall by half within
// a few rows, less than a stripe period, so a filter that takes the stripes
// out of E (two one-period boxes) also rounds E's peak and keeps terms in
// E' and E'' times the stripes; p / E then carries an amplitude and phase
// drift across the halo that moves the fitted period by up to 2.5 % on a
// pure sinusoid (tests/core/halo_rows_test.cpp), and the weight E^2 puts
// the fit on one or two periods, where the harmonics it does not model
// move it further. That was the halo path's +2 % (+2.8 % on a photo).
//
// Here s and g are fitted together, alternately, each given the other: g at
// each radius from the pixels at that radius, s of each row from that
// row's pixels. One row's pixels share s but lie at different radii, so the
// halo's radial shape cannot take up the stripes, however narrow the halo.
// Both steps are ratio estimates (sum of levels over sum of model), the
// maximum-likelihood ones when a pixel's variance grows with its level
// (shot noise, JPEG), which is also why a row's weight is its model sum.
// The saturated core carries no level and is left out. Pure; thread-safe.

#include <vector>

#include "core/image.h"
#include "core/light_blobs.h"
#include "core/stripe_period.h"

namespace vlp {

// A region of more pixels, or more rows than a row profile may hold
// (kMaxProfileRows), is refused before anything is allocated: a halo is a
// crop's worth (core/stripe_decoder.h kMaxCropPixels).
inline constexpr long kMaxHaloRegionPixels = 1L << 20;

struct HaloRowsConfig {
  // Pixels at or above this are clipped (JPEG ringing leaves clipped
  // pixels a few DN under full scale). The disc out to the farthest one,
  // and this margin beyond (the blur's), is the core: left out.
  int saturated_dn = 250;
  double core_margin_px = 1.0;
  // Alternations of the two steps; the fit stops earlier once no row's
  // level moves by more than `tolerance` of the largest level.
  int max_iterations = 30;
  double tolerance = 1e-5;
  // Rows whose weight is under this fraction of the largest are left out
  // (the halo's faint rim: a level over almost no light).
  double min_weight_fraction = 0.05;
};

// The rows region.y_min..region.y_max of `image` (region within it): each
// row's level s(y) (sample i is row region.y_min + i; row_offset set so)
// and its weight, from the pixels of region's columns about the centre
// (centre_x_px, centre_y_px), image coordinates. Levels share an arbitrary
// scale. Empty when the region is not inside the image, is over the limits
// above, or holds no light.
RowProfile halo_row_levels(const GrayImageView& image, const Blob& region, double background_dn,
                           double centre_x_px, double centre_y_px, const HaloRowsConfig& config = {});

}  // namespace vlp
