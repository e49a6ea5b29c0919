#include "core/disc_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>

#include "core/pixel_kernels.h"

namespace vlp {
namespace {

struct RowEdges {
  double left_px = 0.0;
  double right_px = 0.0;
  double y_px = 0.0;
  bool has_left = false;
  bool has_right = false;
  bool clipped = false;
};

// Sub-pixel position where the samples cross `level` between i-1 and i.
double crossing(const std::uint8_t* row, int below, int above, double level) {
  const double a = row[below], b = row[above];
  const double t = (b == a) ? 0.5 : std::clamp((level - a) / (b - a), 0.0, 1.0);
  return below + t * (above - below);
}

// The same in light through `tone`.
double light_crossing(const ToneCurve& tone, const std::uint8_t* row, int below, int above, double level) {
  const double a = tone.at(row[below]), b = tone.at(row[above]);
  const double t = (b == a) ? 0.5 : std::clamp((level - a) / (b - a), 0.0, 1.0);
  return below + t * (above - below);
}

}  // namespace

DiscEdges find_disc_edges(const GrayImageView& image, const Blob& blob, double background,
                          double peak, const DiscEdgeOptions& options, const ToneCurve* tone) {
  if (tone != nullptr && tone->linear()) tone = nullptr;
  DiscEdges out;
  if (image.empty() || peak <= background) return out;
  const int y0 = std::max(blob.y_min, 0), y1 = std::min(blob.y_max, image.height_px - 1);
  // A little beyond the box so the edge's foot is seen; the box holds every
  // pixel above the segmentation level, not the whole soft edge.
  constexpr int kEdgePadPx = 3;
  const int x_lo = std::max(blob.x_min - kEdgePadPx, 0);
  const int x_hi = std::min(blob.x_max + kEdgePadPx, image.width_px - 1);
  const double contrast = peak - background;
  // Pixels at or above this belong to the row's run (integer levels).
  const auto run_threshold =
      static_cast<std::uint8_t>(std::clamp(std::ceil(background + 0.25 * contrast), 0.0, 255.0));

  std::vector<RowEdges> rows;
  rows.reserve(static_cast<std::size_t>(std::max(y1 - y0 + 1, 0)));
  int unclipped = 0;
  for (int y = y0; y <= y1; ++y) {
    const std::uint8_t* row = image.row(y);
    const int first = pixel::first_at_least(row, x_lo, x_hi + 1, run_threshold);
    if (first > x_hi) continue;
    int last = x_hi;
    while (last > first && row[last] < run_threshold) --last;
    const int chord = last - first + 1;
    if (chord < options.min_chord_px) continue;
    // The plateau from the inner half of the chord, clear of both edges.
    const int p0 = first + chord / 4, p1 = last - chord / 4;
    const double plateau = static_cast<double>(pixel::row_sum(row + p0, p1 - p0 + 1)) / (p1 - p0 + 1);
    if (plateau - background < options.min_plateau_fraction * contrast) continue;
    const double half = background + 0.5 * (plateau - background);

    RowEdges e;
    e.y_px = y;
    e.clipped = plateau >= options.saturation_level;
    int i = first, j = last;
    if (tone == nullptr) {
      while (i <= last && row[i] < half) ++i;
      while (j >= first && row[j] < half) --j;
    } else {
      double plateau_light = 0.0;
      for (int x = p0; x <= p1; ++x) plateau_light += tone->at(row[x]);
      plateau_light /= (p1 - p0 + 1);
      const double half_light = 0.5 * (tone->at(background) + plateau_light);
      while (i <= last && tone->at(row[i]) < half_light) ++i;
      while (j >= first && tone->at(row[j]) < half_light) --j;
      if (i > x_lo && i <= last) e.left_px = light_crossing(*tone, row, i - 1, i, half_light);
      if (j < x_hi && j >= first) e.right_px = light_crossing(*tone, row, j + 1, j, half_light);
    }
    if (i > x_lo && i <= last) {
      if (tone == nullptr) e.left_px = crossing(row, i - 1, i, half);
      e.has_left = true;
    } else if (i == x_lo && x_lo == 0) {
      out.touches_border = true;
    }
    if (j < x_hi && j >= first) {
      if (tone == nullptr) e.right_px = crossing(row, j + 1, j, half);
      e.has_right = true;
    } else if (j == x_hi && x_hi == image.width_px - 1) {
      out.touches_border = true;
    }
    if (!e.has_left && !e.has_right) continue;
    if (!e.clipped) ++unclipped;
    rows.push_back(e);
  }

  const bool drop_clipped = unclipped >= options.min_unclipped_rows;
  out.points.reserve(2 * rows.size());
  for (const RowEdges& e : rows) {
    if (e.clipped && drop_clipped) continue;
    out.saturated = out.saturated || e.clipped;
    if (e.has_left) out.points.emplace_back(e.left_px, e.y_px);
    if (e.has_right) out.points.emplace_back(e.right_px, e.y_px);
    ++out.rows_used;
  }
  return out;
}

Expected<CircleFit> fit_circle(std::span<const Eigen::Vector2d> points) {
  const int n = static_cast<int>(points.size());
  if (n < kMinCircleFitPoints || n > kMaxCircleFitPoints) {
    return make_error(ErrorCode::kInvalidArgument,
                      "circle fit needs " + std::to_string(kMinCircleFitPoints) + ".." +
                          std::to_string(kMaxCircleFitPoints) + " points, got " +
                          std::to_string(n));
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) return make_error(ErrorCode::kInvalidArgument, "circle fit: non-finite point");
    mean += p;
  }
  mean /= n;
  double spread = 0.0;  // farthest point from the mean
  for (const Eigen::Vector2d& p : points) spread = std::max(spread, (p - mean).norm());

  // Kasa: minimise sum (x^2 + y^2 + D x + E y + F)^2 about the mean, which
  // keeps the normal equations well conditioned.
  // Sums written out: Eigen's 3x3 outer products cost more here.
  double sxx = 0.0, sxy = 0.0, syy = 0.0, sx = 0.0, sy = 0.0, sxr = 0.0, syr = 0.0, sr = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const double x = p.x() - mean.x(), y = p.y() - mean.y(), r2 = x * x + y * y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    sx += x;
    sy += y;
    sxr += x * r2;
    syr += y * r2;
    sr += r2;
  }
  Eigen::Matrix3d ata;
  ata << sxx, sxy, sx, sxy, syy, sy, sx, sy, static_cast<double>(n);
  const Eigen::Vector3d atb(-sxr, -syr, -sr);
  const Eigen::LDLT<Eigen::Matrix3d> kasa(ata);
  if (kasa.info() != Eigen::Success || !kasa.isPositive()) {
    return make_error(ErrorCode::kNoSolution, "circle fit: degenerate points");
  }
  const Eigen::Vector3d def = kasa.solve(atb);
  Eigen::Vector2d c(-0.5 * def.x(), -0.5 * def.y());
  double r2 = c.squaredNorm() - def.z();
  if (!std::isfinite(r2) || r2 <= 0.0) {
    return make_error(ErrorCode::kNoSolution, "circle fit: points are collinear");
  }
  double r = std::sqrt(r2);

  // Geometric refinement: Gauss-Newton on the radial residuals, which the
  // algebraic fit biases when the arc is partial.
  constexpr int kMaxIterations = 20;
  // Converges in two or three steps; a micro-pixel is far below the
  // centre's own uncertainty (hundredths of a pixel).
  constexpr double kStepTolerancePx = 1e-6;
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  double sum_sq = 0.0;
  double last_step_px = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < kMaxIterations && !(last_step_px < kStepTolerancePx); ++iter) {
    jtj.setZero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    sum_sq = 0.0;
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d d = p - mean - c;
      const double dist = d.norm();
      if (dist < 1e-12) continue;
      const double jx = -d.x() / dist, jy = -d.y() / dist;
      const double res = dist - r;
      // J = (jx, jy, -1): the lower triangle, mirrored after the loop.
      jtj(0, 0) += jx * jx;
      jtj(1, 0) += jy * jx;
      jtj(1, 1) += jy * jy;
      jtj(2, 0) -= jx;
      jtj(2, 1) -= jy;
      jtj(2, 2) += 1.0;
      jtr(0) += jx * res;
      jtr(1) += jy * res;
      jtr(2) -= res;
      sum_sq += res * res;
    }
    jtj(0, 1) = jtj(1, 0);
    jtj(0, 2) = jtj(2, 0);
    jtj(1, 2) = jtj(2, 1);
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(jtj);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::Vector3d step = -ldlt.solve(jtr);
    if (!step.allFinite()) {
      return make_error(ErrorCode::kNoSolution, "circle fit: geometric refinement diverged");
    }
    c += step.head<2>();
    r += step.z();
    last_step_px = step.norm();
  }
  if (!(r > 0.0) || !c.allFinite()) {
    return make_error(ErrorCode::kNoSolution, "circle fit: no positive radius");
  }
  // Still stepping this far at the last iteration (or stopped by a singular
  // system): the fit wandered, as on points that lie on no circle (the two
  // sides of a strip light), and its centre means nothing.
  constexpr double kMaxFinalStepPx = 1e-3;
  if (!(last_step_px <= kMaxFinalStepPx)) {
    return make_error(ErrorCode::kNoSolution, "circle fit: geometric refinement did not converge in " +
                                                  std::to_string(kMaxIterations) + " steps (last step " +
                                                  std::to_string(last_step_px) + " px)");
  }
  // Points on an arc this flat (or on two near-parallel lines) fix no
  // circle: the radius runs off far beyond the points themselves. An arc of
  // a few degrees is no disc edge either.
  constexpr double kMaxRadiusPerSpread = 50.0;
  if (r > kMaxRadiusPerSpread * std::max(spread, 1.0)) {
    return make_error(ErrorCode::kNoSolution, "circle fit: radius " + std::to_string(r) + " px for points within " +
                                                  std::to_string(spread) + " px (nearly collinear)");
  }

  CircleFit fit;
  fit.cx_px = c.x() + mean.x();
  fit.cy_px = c.y() + mean.y();
  fit.radius_px = r;
  fit.point_count = n;
  fit.rms_residual_px = std::sqrt(sum_sq / n);
  const double variance = n > 3 ? sum_sq / (n - 3) : sum_sq;
  const Eigen::LDLT<Eigen::Matrix3d> cov(jtj);
  fit.covariance = variance * cov.solve(Eigen::Matrix3d::Identity());
  return fit;
}

}  // namespace vlp
