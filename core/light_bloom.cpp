#include "core/light_bloom.h"

#include <algorithm>
#include <vector>

#include "core/pixel_kernels.h"

namespace vlp {

std::uint8_t box_peak(const GrayImageView& image, const Blob& box) {
  std::uint8_t peak = 0;
  for (int y = box.y_min; y <= box.y_max; ++y)
    peak = std::max(peak, pixel::row_max(image.row(y) + box.x_min, box.width()));
  return peak;
}

std::optional<Bloom> find_bloom(const GrayImageView& image, const Blob& core, const BloomRule& rule) {
  if (image.empty() || rule.level == 0 || rule.max_growth_px < 0) return std::nullopt;
  const int x0 = std::max(core.x_min - rule.max_growth_px, 0);
  const int y0 = std::max(core.y_min - rule.max_growth_px, 0);
  const int x1 = std::min(core.x_max + rule.max_growth_px, image.width_px - 1);
  const int y1 = std::min(core.y_max + rule.max_growth_px, image.height_px - 1);
  if (x1 < x0 || y1 < y0) return std::nullopt;
  const GrayImageView window = image.crop(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  // The halo's bands overlap the core's columns almost entirely; the rule
  // is the decoder's for the bands of one disc.
  const std::vector<Blob> blobs = find_blobs(window, rule.level, BlobMergeRule{0.5, rule.max_row_gap});
  const double cx = 0.5 * (core.x_min + core.x_max) - x0, cy = 0.5 * (core.y_min + core.y_max) - y0;
  for (const Blob& b : blobs) {  // largest first
    if (cx < b.x_min || cx > b.x_max || cy < b.y_min || cy > b.y_max) continue;
    Bloom bloom;
    bloom.box = Blob{b.x_min + x0, b.y_min + y0, b.x_max + x0, b.y_max + y0, b.pixel_count};
    bloom.reaches_window_side =
        b.x_min == 0 || b.y_min == 0 || b.x_max == window.width_px - 1 || b.y_max == window.height_px - 1;
    // A bloom is never smaller than its own core.
    bloom.box.x_min = std::min(bloom.box.x_min, core.x_min);
    bloom.box.y_min = std::min(bloom.box.y_min, core.y_min);
    bloom.box.x_max = std::max(bloom.box.x_max, core.x_max);
    bloom.box.y_max = std::max(bloom.box.y_max, core.y_max);
    return bloom;
  }
  return std::nullopt;
}

}  // namespace vlp
