#pragma once
// The bloom of a saturated light. A bare LED photographed at an exposure
// that suits the room is a small saturated core inside a wide, dim halo
// (scatter in the lens and on the sensor), and the rolling shutter stripes
// the halo as it does the core: the stripes show across the whole bloom,
// several times the core's width, while a threshold set from the peak sees
// the core alone. Shared by the ROI extractor (the crop must hold the
// bloom) and the decoder (the stripes are read across it).

#include <cstdint>
#include <optional>

#include "core/image.h"
#include "core/light_blobs.h"

namespace vlp {

struct BloomRule {
  std::uint8_t level = 0;  // pixels at or above it belong to the bloom
  int max_row_gap = 24;    // dark stripe rows between bands of the bloom
  int max_growth_px = 0;   // how far past the core's box the bloom may reach, per side
};

struct Bloom {
  Blob box;  // in the image's coordinates
  // The bloom ran into the searched window's side (or the image's): it may
  // be larger than `box`.
  bool reaches_window_side = false;
};

// The lit component at rule.level that holds the centre of `core` (a blob
// of `image`), searched within core's box grown by rule.max_growth_px;
// nullopt when the core's centre is not lit at that level or the level is
// zero. Costs one threshold-and-label pass over the window.
std::optional<Bloom> find_bloom(const GrayImageView& image, const Blob& core, const BloomRule& rule);

// Largest pixel of the box (inclusive bounds inside the image).
std::uint8_t box_peak(const GrayImageView& image, const Blob& box);

}  // namespace vlp
