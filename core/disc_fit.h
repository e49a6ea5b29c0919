#pragma once
// Sub-pixel centre and diameter of one striped LED disc.
//
// Dark stripes remove whole rows from the disc and partially exposed rows
// are dimmer (calibration paper, Fig. 5), so neither a blob centroid nor a
// fixed threshold is unbiased. Instead each bright row gives its left and
// right edge where the row crosses half of its *own* plateau above the
// background, and a circle is fitted to all edge points: algebraic (Kasa)
// to start, then geometric least squares (Gauss-Newton on the radial
// residual). The half-plateau crossing of a symmetric blurred edge lies on
// the true edge, so the diameter is unbiased, which depth needs.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "core/expected.h"
#include "core/image.h"
#include "core/light_blobs.h"
#include "core/tone_curve.h"

namespace vlp {

inline constexpr int kMinCircleFitPoints = 6;
inline constexpr int kMaxCircleFitPoints = 1 << 15;

struct DiscEdgeOptions {
  // Rows whose plateau is below this fraction of the brightest plateau
  // above background are skipped: too little signal for a sharp edge.
  double min_plateau_fraction = 0.5;
  // A row whose plateau reaches this level is clipped: its half level is
  // not half of the true edge. Clipped rows are used only when too few
  // unclipped ones remain.
  double saturation_level = 245.0;
  // At least this many unclipped rows before the clipped ones are dropped.
  int min_unclipped_rows = 12;
  // Rows with a run shorter than this have no plateau to measure.
  int min_chord_px = 6;
};

struct DiscEdges {
  std::vector<Eigen::Vector2d> points;  // (x, y) in the image's pixel centres
  int rows_used = 0;
  bool saturated = false;  // clipped rows had to be used
  bool touches_border = false;  // a bright row ran into the image's side
};

// Left/right half-plateau crossings of the rows of `blob` in `image`.
// `background` is the level outside the disc, `peak` the brightest plateau.
// With a non-linear `tone`, half-way is taken in light, not in values: the
// crossing of the light half-way between background and plateau, which for
// a symmetric blur is the true edge (tone_curve.h). Rows are chosen by
// their values either way.
DiscEdges find_disc_edges(const GrayImageView& image, const Blob& blob, double background,
                          double peak, const DiscEdgeOptions& options = {}, const ToneCurve* tone = nullptr);

struct CircleFit {
  double cx_px = 0.0;
  double cy_px = 0.0;
  double radius_px = 0.0;
  double rms_residual_px = 0.0;
  // Covariance of (cx, cy, r) from the residuals and the Jacobian.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int point_count = 0;
};

// Algebraic then geometric least-squares circle through `points`. Fails
// with kInvalidArgument for fewer than kMinCircleFitPoints or more than
// kMaxCircleFitPoints points, non-finite values, and kNoSolution when the
// points are collinear, the geometric refinement does not converge, or the
// radius exceeds 50 times the points' spread about their mean (an arc too
// flat to fix a circle, or two near-parallel lines such as a strip light's
// sides): whatever it returns is a circle the points really describe.
Expected<CircleFit> fit_circle(std::span<const Eigen::Vector2d> points);

}  // namespace vlp
