#pragma once
// Bright blobs in an 8-bit image: threshold, run-length connected components,
// then the merge that puts the bands of one striped disc back together. The
// rolling shutter cuts an LED's disc into horizontal bands separated by dark
// rows, so plain connected components see one disc as several blobs.
// Shared by the robot-side ROI extractor (on a decimated frame) and the
// server-side decoder (on a full-resolution crop).

#include <cstdint>
#include <vector>

#include "core/image.h"

namespace vlp {

// Blob counts are bounded so that any pixels (noise, a checkerboard) cost a
// bounded time: the brightest-first rest is dropped.
inline constexpr int kMaxBlobRuns = 1 << 16;
inline constexpr int kMaxBlobs = 256;

// Inclusive pixel bounds of one blob, in the coordinates of the labelled image.
struct Blob {
  int x_min = 0;
  int y_min = 0;
  int x_max = 0;
  int y_max = 0;
  int pixel_count = 0;  // pixels at or above the threshold
  int width() const { return x_max - x_min + 1; }
  int height() const { return y_max - y_min + 1; }
};

struct BlobMergeRule {
  // Two blobs are one disc when their column ranges overlap by at least
  // this fraction of the narrower one...
  double min_column_overlap = 0.5;
  // ...and the dark gap between their row ranges is at most this many rows.
  int max_row_gap = 8;
};

// Blobs of pixels >= threshold (8-connected), with stripe bands merged by
// `rule`. Sorted by pixel_count, largest first; at most kMaxBlobs.
std::vector<Blob> find_blobs(const GrayImageView& image, std::uint8_t threshold,
                             const BlobMergeRule& rule);

}  // namespace vlp
