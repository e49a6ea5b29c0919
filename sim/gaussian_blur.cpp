#include "sim/gaussian_blur.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace vlp::sim {

int gaussian_radius_px(double sigma_px) { return sigma_px > 0.0 ? static_cast<int>(std::ceil(3.0 * sigma_px)) : 0; }

void gaussian_blur(std::vector<float>& image, int width_px, int height_px, double sigma_px,
                   std::vector<float>& scratch) {
  const int radius = gaussian_radius_px(sigma_px);
  if (radius == 0 || width_px <= 0 || height_px <= 0) return;
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) {
    const double k = std::exp(-0.5 * i * i / (sigma_px * sigma_px));
    kernel[static_cast<std::size_t>(i + radius)] = static_cast<float>(k);
    sum += k;
  }
  for (auto& k : kernel) k = static_cast<float>(static_cast<double>(k) / sum);  // unit gain: blur moves light, never adds it

  const auto w = static_cast<std::size_t>(width_px), h = static_cast<std::size_t>(height_px);
  scratch.assign(w * h, 0.0f);
  // Horizontal pass: image -> scratch.
  for (std::size_t y = 0; y < h; ++y) {
    const float* in = image.data() + y * w;
    float* out = scratch.data() + y * w;
    for (int x = 0; x < width_px; ++x) {
      float acc = 0.0f;
      for (int i = -radius; i <= radius; ++i)
        acc += kernel[static_cast<std::size_t>(i + radius)] * in[std::clamp(x + i, 0, width_px - 1)];
      out[x] = acc;
    }
  }
  // Vertical pass: scratch -> image, a row at a time so memory is read in order.
  std::fill(image.begin(), image.end(), 0.0f);
  for (int y = 0; y < height_px; ++y) {
    float* out = image.data() + static_cast<std::size_t>(y) * w;
    for (int i = -radius; i <= radius; ++i) {
      const float k = kernel[static_cast<std::size_t>(i + radius)];
      const float* in = scratch.data() + static_cast<std::size_t>(std::clamp(y + i, 0, height_px - 1)) * w;
      for (std::size_t x = 0; x < w; ++x) out[x] += k * in[x];
    }
  }
}

}  // namespace vlp::sim
