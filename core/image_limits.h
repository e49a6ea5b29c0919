#pragma once
// Image size limits, in one place, for the two kinds of image the project
// handles:
//  - full frames: what a robot's camera delivers and the SDK (or replay)
//    searches for LED-ROIs, what recordings may store. Sized for sensors up
//    to 64 MP (a 33 MP phone camera, 7712x4352, fits with headroom).
//  - crops: the LED-ROIs the server decodes one by one. A crop holds one
//    light and its margin, so its limit stays far below a frame's; the
//    server's configured limit (limits.max_crop_pixels) lies below
//    kMaxCropPixels (core/stripe_decoder.h), the decoder's own ceiling.
// Every limit is checked before anything of that size is allocated.

#include <cstdint>

namespace vlp {

// A full frame: at most this many pixels (64 Mi, "64 MP") and this many per
// side. The side limit alone would let 16384 x 16384 (268 MP) through.
inline constexpr std::uint64_t kMaxFramePixels = std::uint64_t{1} << 26;
inline constexpr int kMaxFrameSidePx = 16384;

}  // namespace vlp
