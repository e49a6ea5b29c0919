#include "core/halo_rows.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vlp {
namespace {

// One unclipped pixel of the region: its level above the background and
// its place on the radial profile (between bins `bin` and `bin` + 1, one
// pixel of radius apart, linearly).
struct HaloPixel {
  float level_dn;
  float fraction;
  std::uint16_t bin;
  std::uint16_t row;
};

}  // namespace

RowProfile halo_row_levels(const GrayImageView& image, const Blob& region, double background_dn,
                           double centre_x_px, double centre_y_px, const HaloRowsConfig& config) {
  RowProfile profile;
  const int rows = region.height(), cols = region.width();
  if (image.empty() || rows <= 0 || cols <= 0 || region.x_min < 0 || region.y_min < 0 ||
      region.x_max >= image.width_px || region.y_max >= image.height_px ||
      !std::isfinite(centre_x_px) || !std::isfinite(centre_y_px)) {
    return profile;
  }
  if (rows > kMaxProfileRows || static_cast<long>(rows) * cols > kMaxHaloRegionPixels) return profile;
  // One-pixel radial bins out to the region's far corner, numbered in 16
  // bits: a centre so far off that they would not fit is refused.
  const double far_x = std::max(std::abs(region.x_min - centre_x_px), std::abs(region.x_max - centre_x_px));
  const double far_y = std::max(std::abs(region.y_min - centre_y_px), std::abs(region.y_max - centre_y_px));
  const double max_radius = std::hypot(far_x, far_y);
  constexpr double kMaxRadiusPx = 60000.0;
  if (!(max_radius < kMaxRadiusPx)) return profile;
  const auto bins = static_cast<std::size_t>(max_radius) + 2;

  // The core is left out whole, out to its farthest clipped pixel: there
  // the light is the sharp image of the emitter, far above full scale and
  // too steep for a profile in whole pixels, and a pixel that clips when
  // the LED is on says little of its level in the rows where it is partly
  // on. Leaving the same pixels out of every row also keeps the rows'
  // weights smooth, not periodic with the stripes.
  double core_radius = -1.0;
  for (int y = region.y_min; y <= region.y_max; ++y) {
    const std::uint8_t* row = image.row(y);
    for (int x = region.x_min; x <= region.x_max; ++x)
      if (row[x] >= config.saturated_dn) core_radius = std::max(core_radius, std::hypot(x - centre_x_px, y - centre_y_px));
  }
  if (core_radius >= 0.0) core_radius += config.core_margin_px;

  std::vector<HaloPixel> pixels;
  pixels.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  for (int i = 0; i < rows; ++i) {
    const int y = region.y_min + i;
    const std::uint8_t* row = image.row(y);
    const double dy = y - centre_y_px;
    for (int x = region.x_min; x <= region.x_max; ++x) {
      const double r = std::hypot(x - centre_x_px, dy);
      if (r <= core_radius) continue;
      const auto bin = static_cast<std::uint16_t>(r);
      pixels.push_back(HaloPixel{static_cast<float>(row[x] - background_dn), static_cast<float>(r - bin), bin,
                                 static_cast<std::uint16_t>(i)});
    }
  }

  // A uniform start: the first g is then the halo's mean at each radius,
  // where a circle's pixels span many stripes, which is near the truth
  // already. (Starting from the row sums over their envelope carries that
  // estimate's ripple along a direction the fit is slow to correct.)
  std::vector<double> level(static_cast<std::size_t>(rows), 1.0);
  std::vector<double> radial(bins, 0.0), radial_sum(bins), radial_model(bins);
  std::vector<double> row_sum(static_cast<std::size_t>(rows)), row_model(static_cast<std::size_t>(rows));
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    // g(r) given s: the pixels at each radius over what s puts there.
    std::fill(radial_sum.begin(), radial_sum.end(), 0.0);
    std::fill(radial_model.begin(), radial_model.end(), 0.0);
    for (const HaloPixel& p : pixels) {
      const double s = level[p.row], f = static_cast<double>(p.fraction), dn = static_cast<double>(p.level_dn);
      radial_sum[p.bin] += (1.0 - f) * dn;
      radial_model[p.bin] += (1.0 - f) * s;
      radial_sum[p.bin + 1u] += f * dn;
      radial_model[p.bin + 1u] += f * s;
    }
    for (std::size_t b = 0; b < bins; ++b) radial[b] = radial_model[b] > 0.0 ? radial_sum[b] / radial_model[b] : 0.0;

    // s(y) given g: each row's pixels over what g puts there.
    std::fill(row_sum.begin(), row_sum.end(), 0.0);
    std::fill(row_model.begin(), row_model.end(), 0.0);
    for (const HaloPixel& p : pixels) {
      const double f = static_cast<double>(p.fraction);
      const double g = (1.0 - f) * radial[p.bin] + f * radial[p.bin + 1u];
      row_sum[p.row] += static_cast<double>(p.level_dn);
      row_model[p.row] += g;
    }
    double largest = 0.0, moved = 0.0;
    for (std::size_t i = 0; i < level.size(); ++i) {
      const double next = row_model[i] > 0.0 ? row_sum[i] / row_model[i] : 0.0;
      moved = std::max(moved, std::abs(next - level[i]));
      largest = std::max(largest, std::abs(next));
      level[i] = next;
    }
    if (!(largest > 0.0)) return RowProfile{};
    if (moved <= config.tolerance * largest) break;
  }

  profile.row_offset = region.y_min;
  profile.value = std::move(level);
  profile.weight.assign(static_cast<std::size_t>(rows), 0.0);
  const double heaviest = *std::max_element(row_model.begin(), row_model.end());
  if (!(heaviest > 0.0)) return RowProfile{};
  for (std::size_t i = 0; i < row_model.size(); ++i) {
    const double w = row_model[i] / heaviest;
    if (w >= config.min_weight_fraction) profile.weight[i] = w;
    else profile.value[i] = 0.0;
  }
  return profile;
}

}  // namespace vlp
