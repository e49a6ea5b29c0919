#pragma once
// A small analytic renderer of rolling-shutter LED discs for the vision
// tests. Each row's brightness is the exact fraction of that row's exposure
// window [t_row, t_row + exposure] during which a 50%-duty square wave is on
// (partial rows as in the calibration paper's Fig. 5); the disc has a soft
// (erf) edge centred on its true radius; optional Gaussian optical blur over
// the whole image, Gaussian noise, 8-bit rounding and clipping.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/image.h"

namespace vlp::testing {

struct SyntheticDisc {
  double cx_px = 0.0;  // sensor pixels (pixel centres at integers)
  double cy_px = 0.0;
  double diameter_px = 100.0;
  double frequency_hz = 0.0;  // 0: unmodulated (always on)
  double phase_s = 0.0;       // square wave on during [0, T/2) of (t + phase) mod T
  double amplitude = 180.0;   // level above background when fully on
  // Image motion (px/s): the rolling shutter sees row r at time r*line_time,
  // so a moving disc is sheared. Zero for a still disc.
  double vx_px_per_s = 0.0;
  double vy_px_per_s = 0.0;
};

// An unmodulated rectangle with soft edges (a strip light).
struct SyntheticStrip {
  double x0_px = 0.0, y0_px = 0.0, x1_px = 0.0, y1_px = 0.0;
  double amplitude = 180.0;
};

struct SyntheticScene {
  int sensor_width_px = 2048;
  int sensor_height_px = 1536;
  double line_time_s = 29e-6;
  double exposure_s = 60e-6;
  double background = 20.0;
  double edge_sigma_px = 0.5;  // disc edge softness before blur
  double blur_sigma_px = 0.0;  // optical blur of the whole image
  double noise_sigma = 0.0;
  std::uint32_t seed = 1;
  std::vector<SyntheticDisc> discs;
  std::vector<SyntheticStrip> strips;
};

// Time the square wave of frequency f has been on during [0, t].
inline double on_time_s(double t, double f) {
  const double period = 1.0 / f;
  const double cycles = std::floor(t / period);
  const double rest = t - cycles * period;
  return cycles * 0.5 * period + std::min(rest, 0.5 * period);
}

// Fraction of [t0, t0 + exposure] the LED was on.
inline double on_fraction(double t0, double exposure, double f) {
  if (f <= 0.0) return 1.0;
  return (on_time_s(t0 + exposure, f) - on_time_s(t0, f)) / exposure;
}

inline double soft_coverage(double signed_distance, double sigma) {
  return 0.5 * std::erfc(signed_distance / (std::sqrt(2.0) * sigma));
}

inline void gaussian_blur(std::vector<double>& img, int w, int h, double sigma) {
  if (sigma <= 0.0) return;
  const int radius = static_cast<int>(std::ceil(3.5 * sigma));
  std::vector<double> k(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) {
    k[static_cast<std::size_t>(i + radius)] = std::exp(-0.5 * i * i / (sigma * sigma));
    sum += k[static_cast<std::size_t>(i + radius)];
  }
  for (double& v : k) v /= sum;
  std::vector<double> tmp(img.size());
  auto at = [&](const std::vector<double>& a, int x, int y) {
    x = std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    return a[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int i = -radius; i <= radius; ++i) s += k[static_cast<std::size_t>(i + radius)] * at(img, x + i, y);
      tmp[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int i = -radius; i <= radius; ++i) s += k[static_cast<std::size_t>(i + radius)] * at(tmp, x, y + i);
      img[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] = s;
    }
}

// Renders the sensor window [x0, x0 + w) x [y0, y0 + h). The blur sees
// only the window (edge pixels replicated), so keep lights clear of it.
inline GrayImage render(const SyntheticScene& scene, int x0, int y0, int w, int h) {
  std::vector<double> img(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0);
  for (const SyntheticDisc& d : scene.discs) {
    const double r = 0.5 * d.diameter_px;
    const double reach = r + 5.0 * scene.edge_sigma_px + 2.0;
    for (int y = 0; y < h; ++y) {
      const int sensor_row = y0 + y;
      const double t_row = sensor_row * scene.line_time_s;
      const double t_mid = t_row + 0.5 * scene.exposure_s;
      const double cx = d.cx_px + d.vx_px_per_s * t_mid;
      const double cy = d.cy_px + d.vy_px_per_s * t_mid;
      const double dy = sensor_row - cy;
      if (std::abs(dy) > reach) continue;
      const double level = d.amplitude * on_fraction(t_row + d.phase_s, scene.exposure_s, d.frequency_hz);
      const int xa = std::max(0, static_cast<int>(std::floor(cx - reach)) - x0);
      const int xb = std::min(w - 1, static_cast<int>(std::ceil(cx + reach)) - x0);
      for (int x = xa; x <= xb; ++x) {
        const double dx = (x0 + x) - cx;
        const double dist = std::sqrt(dx * dx + dy * dy);
        img[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] +=
            level * soft_coverage(dist - r, scene.edge_sigma_px);
      }
    }
  }
  for (const SyntheticStrip& s : scene.strips) {
    for (int y = 0; y < h; ++y) {
      const double sy = y0 + y;
      const double cov_y = soft_coverage(s.y0_px - sy, scene.edge_sigma_px) *
                           soft_coverage(sy - s.y1_px, scene.edge_sigma_px);
      if (cov_y < 1e-6) continue;
      for (int x = 0; x < w; ++x) {
        const double sx = x0 + x;
        const double cov = cov_y * soft_coverage(s.x0_px - sx, scene.edge_sigma_px) *
                           soft_coverage(sx - s.x1_px, scene.edge_sigma_px);
        img[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] +=
            s.amplitude * cov;
      }
    }
  }
  gaussian_blur(img, w, h, scene.blur_sigma_px);
  std::mt19937 rng(scene.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  GrayImage out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = scene.background +
                 img[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
      if (scene.noise_sigma > 0.0) v += scene.noise_sigma * noise(rng);
      out.at(x, y) = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  return out;
}

}  // namespace vlp::testing
