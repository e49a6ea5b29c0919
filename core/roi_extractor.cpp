#include "core/roi_extractor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>

#include "core/light_blobs.h"
#include "core/light_bloom.h"
#include "core/pixel_kernels.h"

namespace vlp {
namespace {

Status field_error(const char* field, double value) {
  return make_error(ErrorCode::kInvalidArgument,
                    std::string("RoiExtractorConfig.") + field + " = " + std::to_string(value) +
                        " is out of range");
}

// Inclusive box in full-frame pixels.
struct Box {
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;
  int width() const { return x_max - x_min + 1; }
  int height() const { return y_max - y_min + 1; }
  double cx() const { return 0.5 * (x_min + x_max); }
  double cy() const { return 0.5 * (y_min + y_max); }
};

// Block maximum of `region` by `factor` into `out` (row-major, returns its
// width and height). The maximum keeps every bright stripe row.
GrayImageView decimate_max(const GrayImageView& region, int factor, std::vector<std::uint8_t>& out,
                           std::vector<std::uint8_t>& row_max) {
  const int dw = (region.width_px + factor - 1) / factor;
  const int dh = (region.height_px + factor - 1) / factor;
  out.resize(static_cast<std::size_t>(dw) * static_cast<std::size_t>(dh));
  row_max.resize(static_cast<std::size_t>(dw) * static_cast<std::size_t>(factor));
  const int w = region.width_px;
  for (int dy = 0; dy < dh; ++dy) {
    std::uint8_t* acc = row_max.data();
    std::fill(acc, acc + w, std::uint8_t{0});
    const int y_end = std::min((dy + 1) * factor, region.height_px);
    for (int y = dy * factor; y < y_end; ++y) {
      const std::uint8_t* src = region.row(y);
      pixel::max_into(acc, src, w);
    }
    std::uint8_t* dst = out.data() + static_cast<std::size_t>(dy) * static_cast<std::size_t>(dw);
    for (int bx = 0; bx < dw; ++bx) {
      const int x0 = bx * factor, x1 = std::min(x0 + factor, w);
      std::uint8_t m = 0;
      for (int x = x0; x < x1; ++x) m = std::max(m, acc[x]);
      dst[bx] = m;
    }
  }
  return GrayImageView{out.data(), dw, dh, dw};
}

}  // namespace

Status validate(const RoiExtractorConfig& c) {
  if (c.decimation < 1 || c.decimation > kMaxDecimation) return field_error("decimation", c.decimation);
  if (!(c.relative_threshold >= 0.0 && c.relative_threshold < 1.0)) {
    return field_error("relative_threshold", c.relative_threshold);
  }
  if (c.min_contrast < 1 || c.min_contrast > 255) return field_error("min_contrast", c.min_contrast);
  if (c.min_blob_size_px < 1) return field_error("min_blob_size_px", c.min_blob_size_px);
  if (c.max_blob_size_px < c.min_blob_size_px || c.max_blob_size_px > kMaxFrameWidthPx) {
    return field_error("max_blob_size_px", c.max_blob_size_px);
  }
  if (!(c.max_aspect_ratio >= 1.0)) return field_error("max_aspect_ratio", c.max_aspect_ratio);
  if (c.max_stripe_gap_rows < 0 || c.max_stripe_gap_rows > 1024) {
    return field_error("max_stripe_gap_rows", c.max_stripe_gap_rows);
  }
  if (c.margin_px < 0 || c.margin_px > 1024) return field_error("margin_px", c.margin_px);
  if (!(c.margin_fraction >= 0.0 && c.margin_fraction <= 2.0)) {
    return field_error("margin_fraction", c.margin_fraction);
  }
  if (c.max_rois < 1 || c.max_rois > kMaxRois) return field_error("max_rois", c.max_rois);
  if (c.tracking_window_px < 0 || c.tracking_window_px > kMaxFrameWidthPx) {
    return field_error("tracking_window_px", c.tracking_window_px);
  }
  if (c.frames_before_lost < 1 || c.frames_before_lost > kMaxFramesBeforeLost) {
    return field_error("frames_before_lost", c.frames_before_lost);
  }
  if (c.full_search_interval_frames < 1) {
    return field_error("full_search_interval_frames", c.full_search_interval_frames);
  }
  if (c.entry_band_px < 0 || c.entry_band_px > kMaxFrameWidthPx) return field_error("entry_band_px", c.entry_band_px);
  if (c.max_tracking_gap_ns <= 0) return field_error("max_tracking_gap_ns", static_cast<double>(c.max_tracking_gap_ns));
  if (c.bloom_level_dn < 0 || c.bloom_level_dn > 255) return field_error("bloom_level_dn", c.bloom_level_dn);
  if (c.bloom_saturation_dn == 0) return field_error("bloom_saturation_dn", c.bloom_saturation_dn);
  return Status::Ok();
}

Status check_frame(const GrayImageView& frame) {
  if (frame.empty()) return make_error(ErrorCode::kInvalidArgument, "frame is empty");
  if (frame.width_px > kMaxFrameWidthPx || frame.height_px > kMaxFrameHeightPx) {
    return make_error(ErrorCode::kLimitExceeded,
                      "frame " + std::to_string(frame.width_px) + "x" + std::to_string(frame.height_px) +
                          " exceeds " + std::to_string(kMaxFrameWidthPx) + "x" +
                          std::to_string(kMaxFrameHeightPx));
  }
  const std::uint64_t pixels = static_cast<std::uint64_t>(frame.width_px) * static_cast<std::uint64_t>(frame.height_px);
  if (pixels > kMaxFramePixels) {
    return make_error(ErrorCode::kLimitExceeded, "frame " + std::to_string(frame.width_px) + "x" +
                                                     std::to_string(frame.height_px) + " is " + std::to_string(pixels) +
                                                     " pixels, over the limit " + std::to_string(kMaxFramePixels));
  }
  if (frame.stride_bytes < frame.width_px) {
    return make_error(ErrorCode::kInvalidArgument, "frame stride " + std::to_string(frame.stride_bytes) +
                                                       " < width " + std::to_string(frame.width_px));
  }
  return Status::Ok();
}

RoiExtractor::RoiExtractor(RoiExtractorConfig config) : config_(config) {
  if (validate(config_).ok()) return;
  // Replace each bad field by its default, keeping the good ones.
  const RoiExtractorConfig d;
  RoiExtractorConfig& c = config_;
  auto fix = [&](auto RoiExtractorConfig::*field) {
    RoiExtractorConfig probe = d;
    probe.*field = c.*field;
    if (!validate(probe).ok()) c.*field = d.*field;
  };
  fix(&RoiExtractorConfig::decimation);
  fix(&RoiExtractorConfig::min_threshold);
  fix(&RoiExtractorConfig::relative_threshold);
  fix(&RoiExtractorConfig::min_contrast);
  fix(&RoiExtractorConfig::min_blob_size_px);
  fix(&RoiExtractorConfig::max_blob_size_px);
  fix(&RoiExtractorConfig::max_aspect_ratio);
  fix(&RoiExtractorConfig::max_stripe_gap_rows);
  fix(&RoiExtractorConfig::margin_px);
  fix(&RoiExtractorConfig::margin_fraction);
  fix(&RoiExtractorConfig::max_rois);
  fix(&RoiExtractorConfig::tracking_window_px);
  fix(&RoiExtractorConfig::frames_before_lost);
  fix(&RoiExtractorConfig::full_search_interval_frames);
  fix(&RoiExtractorConfig::entry_band_px);
  fix(&RoiExtractorConfig::max_tracking_gap_ns);
  fix(&RoiExtractorConfig::bloom_level_dn);
  fix(&RoiExtractorConfig::bloom_saturation_dn);
  if (!validate(c).ok()) {  // each blob size fine alone, not together
    c.min_blob_size_px = d.min_blob_size_px;
    c.max_blob_size_px = d.max_blob_size_px;
  }
  if (!validate(c).ok()) c = d;
}

bool RoiExtractor::tracking() const { return !tracks_.empty(); }

void RoiExtractor::reset() {
  tracks_.clear();
  frames_since_search_ = 0;
}

Roi RoiExtractor::roi_for(int x_min, int y_min, int x_max, int y_max, int width, int height) const {
  // Rolling-shutter stripes run along rows, so a dark stripe across a disc's
  // top or bottom makes its box shorter than it is wide while the width
  // stays (nearly) the diameter. A disc is as tall as it is wide: the rows
  // missing go on both sides (which one is dark is unknown), each side by at
  // most a dark half-period (max_stripe_gap_rows), so a strip light's box
  // does not balloon.
  const int box_w = x_max - x_min + 1, box_h = y_max - y_min + 1;
  if (box_h < box_w) {
    const int grow = std::min(box_w - box_h, config_.max_stripe_gap_rows);
    y_min -= grow;
    y_max += grow;
  }
  const int size = std::max(x_max - x_min + 1, y_max - y_min + 1);
  const int m = config_.margin_px + static_cast<int>(std::lround(config_.margin_fraction * size));
  const int x0 = std::max(0, x_min - m), y0 = std::max(0, y_min - m);
  const int x1 = std::min(width - 1, x_max + m), y1 = std::min(height - 1, y_max + m);
  return Roi{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

namespace {

// A blob of the decimated image spans whole blocks, so its box can reach up
// to decimation-1 px past the light on every side. The light's exact box:
// its outermost pixels at or above `threshold` lie in the box's outer
// `factor` rows and columns (that block held one), so only those are read.
// Every pixel a crop carries is one the robot compresses and sends and the
// server inflates: at ~170 px crops of a 130 px disc, this slack and a
// generous margin were a third of the pixels.
Box tighten(const GrayImageView& frame, const Box& box, std::uint8_t threshold, int factor) {
  const int w = box.width();
  const auto row_lit = [&](int y) { return pixel::row_max(frame.row(y) + box.x_min, w) >= threshold; };
  Box tight = box;
  while (tight.y_min < box.y_max && tight.y_min < box.y_min + factor - 1 && !row_lit(tight.y_min)) ++tight.y_min;
  while (tight.y_max > tight.y_min && tight.y_max > box.y_max - factor + 1 && !row_lit(tight.y_max)) --tight.y_max;
  const int left_end = std::min(box.x_min + factor, box.x_max + 1);   // columns [x_min, left_end)
  const int right_end = std::max(box.x_max - factor, box.x_min - 1);  // columns (right_end, x_max]
  int x_min = left_end, x_max = right_end;
  for (int y = tight.y_min; y <= tight.y_max; ++y) {
    const std::uint8_t* row = frame.row(y);
    x_min = std::min(x_min, pixel::first_at_least(row, box.x_min, x_min, threshold));
    for (int x = box.x_max; x > x_max; --x) {
      if (row[x] >= threshold) {
        x_max = x;
        break;
      }
    }
  }
  // Nothing lit in the outer columns cannot happen for a blob's own box;
  // keep the block edge rather than guess.
  tight.x_min = x_min < left_end ? x_min : box.x_min;
  tight.x_max = x_max > right_end ? x_max : box.x_max;
  return tight;
}

// A light's box grown to its bloom (core/light_bloom.h) at `bloom_level`,
// within twice its size per side; the box itself when there is no bloom or
// it would exceed max_blob_size_px.
Box grow_to_bloom(const GrayImageView& frame, const Box& box, std::uint8_t bloom_level, const RoiExtractorConfig& c) {
  const Blob core{box.x_min, box.y_min, box.x_max, box.y_max, 0};
  constexpr int kMaxBloomGrowthPerSize = 2;
  const int growth = kMaxBloomGrowthPerSize * std::max(box.width(), box.height());
  const std::optional<Bloom> bloom = find_bloom(frame, core, BloomRule{bloom_level, c.max_stripe_gap_rows, growth});
  if (!bloom) return box;
  const Blob& b = bloom->box;
  if (std::max(b.width(), b.height()) > c.max_blob_size_px) return box;
  return Box{b.x_min, b.y_min, b.x_max, b.y_max};
}

// Lights of `region` (at (ox, oy) in the frame) as full-frame boxes that
// pass the size and shape filters, largest first; saturated ones grown to
// their bloom at `bloom_level` (0: not grown).
std::vector<Box> find_lights(const GrayImageView& frame, int ox, int oy, int w, int h,
                             std::uint8_t threshold, std::uint8_t bloom_level, const RoiExtractorConfig& c,
                             std::vector<std::uint8_t>& decimated, std::vector<std::uint8_t>& scratch) {
  const GrayImageView region = frame.crop(ox, oy, w, h);
  const GrayImageView small = decimate_max(region, c.decimation, decimated, scratch);
  const int gap = (c.max_stripe_gap_rows + c.decimation - 1) / c.decimation;
  const std::vector<Blob> blobs = find_blobs(small, threshold, BlobMergeRule{0.3, gap});
  std::vector<Box> lights;
  for (const Blob& b : blobs) {
    const Box blocks{ox + b.x_min * c.decimation, oy + b.y_min * c.decimation,
                     std::min(ox + (b.x_max + 1) * c.decimation - 1, ox + w - 1),
                     std::min(oy + (b.y_max + 1) * c.decimation - 1, oy + h - 1)};
    Box box = tighten(frame, blocks, threshold, c.decimation);
    auto at_frame_edge = [&] {
      return box.x_min == 0 || box.y_min == 0 || box.x_max == frame.width_px - 1 || box.y_max == frame.height_px - 1;
    };
    auto elongated = [&] {
      return !at_frame_edge() && std::max(box.width(), box.height()) > c.max_aspect_ratio * std::min(box.width(), box.height());
    };
    // Two kinds of light are more than their bright pixels: a saturated
    // core, whose dim bloom carries the stripes, and a dim LED of which one
    // stripe band alone passes the threshold (it looks like a strip light
    // until its bloom is seen). A strip light stays elongated at any level.
    if (bloom_level > 0 &&
        (elongated() || box_peak(frame, Blob{box.x_min, box.y_min, box.x_max, box.y_max, 0}) >= c.bloom_saturation_dn))
      box = grow_to_bloom(frame, box, bloom_level, c);
    const int large = std::max(box.width(), box.height());
    if (large < c.min_blob_size_px || large > c.max_blob_size_px) continue;
    if (elongated()) continue;
    lights.push_back(box);
  }
  return lights;
}

bool overlaps(const Box& a, const Box& b) {
  return a.x_min <= b.x_max && b.x_min <= a.x_max && a.y_min <= b.y_max && b.y_min <= a.y_max;
}

// The light nearest `predicted` within the box grown by `reach`; if it runs
// into the window's side, searched once more around what was found, so a
// light larger than expected still gets its whole box.
std::optional<Box> locate_light(const GrayImageView& frame, Box predicted, int reach, std::uint8_t threshold,
                                std::uint8_t bloom_level, const RoiExtractorConfig& c,
                                std::vector<std::uint8_t>& decimated,
                                std::vector<std::uint8_t>& scratch) {
  std::optional<Box> found;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int x0 = std::clamp(predicted.x_min - reach, 0, frame.width_px - 1);
    const int y0 = std::clamp(predicted.y_min - reach, 0, frame.height_px - 1);
    const int x1 = std::clamp(predicted.x_max + reach, x0, frame.width_px - 1);
    const int y1 = std::clamp(predicted.y_max + reach, y0, frame.height_px - 1);
    const std::vector<Box> lights =
        find_lights(frame, x0, y0, x1 - x0 + 1, y1 - y0 + 1, threshold, bloom_level, c, decimated, scratch);
    found.reset();
    double best = 0.0;
    for (const Box& b : lights) {
      const double d = std::hypot(b.cx() - predicted.cx(), b.cy() - predicted.cy());
      if (!found || d < best) {
        found = b;
        best = d;
      }
    }
    if (!found) break;
    const bool at_window_side = (found->x_min <= x0 && x0 > 0) || (found->y_min <= y0 && y0 > 0) ||
                                (found->x_max >= x1 && x1 < frame.width_px - 1) ||
                                (found->y_max >= y1 && y1 < frame.height_px - 1);
    if (!at_window_side) break;
    predicted = *found;
  }
  return found;
}

}  // namespace

std::vector<Roi> RoiExtractor::extract(const GrayImageView& frame) {
  if (!check_frame(frame).ok()) {
    reset();
    return {};
  }
  if (frame.width_px != frame_width_px_ || frame.height_px != frame_height_px_) {
    reset();
    frame_width_px_ = frame.width_px;
    frame_height_px_ = frame.height_px;
  }
  ++frames_since_search_;
  if (tracks_.empty() || frames_since_search_ >= config_.full_search_interval_frames) {
    return search(frame);
  }
  bool lost_one = false;
  std::vector<Roi> rois = track(frame, &lost_one);
  // Tracking found nothing (the view jumped, e.g. between a survey's
  // stops): search the same frame in full rather than lose it. The robot's
  // SDK and vlp-replay both get this, so both crop the same lights.
  if (lost_one || rois.empty()) return search(frame);
  return rois;
}

std::vector<Roi> RoiExtractor::extract(const GrayImageView& frame, TimeNs t_ns) {
  if (last_t_ns_ && (t_ns < *last_t_ns_ || t_ns - *last_t_ns_ > config_.max_tracking_gap_ns)) reset();
  last_t_ns_ = t_ns;
  return extract(frame);
}

std::vector<Roi> RoiExtractor::search(const GrayImageView& frame) {
  frames_since_search_ = 0;
  const GrayImageView small = decimate_max(frame, config_.decimation, decimated_, scratch_);
  // Frame statistics on the decimated image: median (background) and peak.
  std::array<int, 256> histogram{};
  std::uint8_t peak = 0;
  for (int y = 0; y < small.height_px; ++y) {
    const std::uint8_t* row = small.row(y);
    for (int x = 0; x < small.width_px; ++x) {
      ++histogram[row[x]];
      peak = std::max(peak, row[x]);
    }
  }
  const int total = small.width_px * small.height_px;
  int median = 0;
  for (int seen = 0; median < 256; ++median) {
    seen += histogram[static_cast<std::size_t>(median)];
    if (2 * seen >= total) break;
  }
  std::vector<Track> previous;
  previous.swap(tracks_);
  if (peak - median < config_.min_contrast) return {};
  const double level = median + config_.relative_threshold * (peak - median);
  threshold_ = static_cast<std::uint8_t>(
      std::clamp(std::max<double>(config_.min_threshold, std::ceil(level)), 1.0, 255.0));

  bloom_level_ = config_.bloom_level_dn == 0
                     ? std::uint8_t{0}
                     : static_cast<std::uint8_t>(std::clamp(median + config_.bloom_level_dn, 1, 255));
  if (bloom_level_ >= threshold_) bloom_level_ = 0;  // a bright ceiling: no dim halo to tell from it
  std::vector<Box> lights = find_lights(frame, 0, 0, frame.width_px, frame.height_px, threshold_, bloom_level_,
                                        config_, decimated_, scratch_);
  if (static_cast<int>(lights.size()) > config_.max_rois) lights.resize(static_cast<std::size_t>(config_.max_rois));
  std::vector<Roi> rois;
  for (const Box& b : lights) {
    Track t{b.x_min, b.y_min, b.x_max, b.y_max, 0, 0, 0};
    // Keep the motion of the old track this light continues, if any.
    for (const Track& old : previous) {
      const double dx = b.cx() - 0.5 * (old.x_min + old.x_max) - old.dx_px;
      const double dy = b.cy() - 0.5 * (old.y_min + old.y_max) - old.dy_px;
      if (std::abs(dx) <= config_.tracking_window_px && std::abs(dy) <= config_.tracking_window_px) {
        t.dx_px = static_cast<int>(std::lround(b.cx() - 0.5 * (old.x_min + old.x_max)));
        t.dy_px = static_cast<int>(std::lround(b.cy() - 0.5 * (old.y_min + old.y_max)));
        break;
      }
    }
    tracks_.push_back(t);
    rois.push_back(roi_for(b.x_min, b.y_min, b.x_max, b.y_max, frame.width_px, frame.height_px));
  }
  return rois;
}

std::vector<Roi> RoiExtractor::track(const GrayImageView& frame, bool* lost_one) {
  std::vector<Roi> rois;
  std::vector<Track> kept;
  for (const Track& t : tracks_) {
    // Search the predicted box grown by the window; if the light runs into
    // the window's side, search once more around what was found.
    const Box predicted{t.x_min + t.dx_px, t.y_min + t.dy_px, t.x_max + t.dx_px, t.y_max + t.dy_px};
    const std::optional<Box> found =
        locate_light(frame, predicted, config_.tracking_window_px, threshold_, bloom_level_, config_, decimated_,
                     scratch_);
    if (!found) {
      Track missed = t;
      if (++missed.missed_frames >= config_.frames_before_lost) {
        *lost_one = true;
        continue;
      }
      kept.push_back(missed);
      continue;
    }
    const Box& b = *found;
    // Two tracks that converged on one light: keep the first.
    bool duplicate = false;
    for (const Track& k : kept) {
      if (k.missed_frames == 0 && std::abs(0.5 * (k.x_min + k.x_max) - b.cx()) < 0.5 * b.width() &&
          std::abs(0.5 * (k.y_min + k.y_max) - b.cy()) < 0.5 * b.height()) {
        duplicate = true;
      }
    }
    if (duplicate) continue;
    Track next{b.x_min, b.y_min, b.x_max, b.y_max,
               static_cast<int>(std::lround(b.cx() - 0.5 * (t.x_min + t.x_max))),
               static_cast<int>(std::lround(b.cy() - 0.5 * (t.y_min + t.y_max))), 0};
    kept.push_back(next);
    rois.push_back(roi_for(b.x_min, b.y_min, b.x_max, b.y_max, frame.width_px, frame.height_px));
  }
  add_entering(frame, kept, rois);
  tracks_.swap(kept);
  return rois;
}

void RoiExtractor::add_entering(const GrayImageView& frame, std::vector<Track>& kept, std::vector<Roi>& rois) {
  const int band = config_.entry_band_px;
  if (band <= 0) return;
  const int w = frame.width_px, h = frame.height_px;
  // Top and bottom rows full width, left and right columns between them, so
  // that no pixel is labelled twice; a frame narrower than two bands is one
  // region.
  std::vector<Box> regions;
  if (2 * band >= w || 2 * band >= h) {
    regions.push_back(Box{0, 0, w - 1, h - 1});
  } else {
    regions = {Box{0, 0, w - 1, band - 1}, Box{0, h - band, w - 1, h - 1}, Box{0, band, band - 1, h - band - 1},
               Box{w - band, band, w - 1, h - band - 1}};
  }
  auto known = [&](const Box& b) {
    for (const Track& k : kept) {
      if (overlaps(b, Box{k.x_min + k.dx_px * k.missed_frames, k.y_min + k.dy_px * k.missed_frames,
                          k.x_max + k.dx_px * k.missed_frames, k.y_max + k.dy_px * k.missed_frames}))
        return true;
    }
    return false;
  };
  for (const Box& region : regions) {
    const std::vector<Box> lights = find_lights(frame, region.x_min, region.y_min, region.width(), region.height(),
                                                threshold_, bloom_level_, config_, decimated_, scratch_);
    for (const Box& piece : lights) {
      if (static_cast<int>(kept.size()) >= config_.max_rois) return;
      if (known(piece)) continue;
      // The band may cut the light: its whole box from a window around it.
      const std::optional<Box> whole =
          locate_light(frame, piece, config_.tracking_window_px, threshold_, bloom_level_, config_, decimated_,
                       scratch_);
      if (!whole || known(*whole)) continue;
      kept.push_back(Track{whole->x_min, whole->y_min, whole->x_max, whole->y_max, 0, 0, 0});
      rois.push_back(roi_for(whole->x_min, whole->y_min, whole->x_max, whole->y_max, w, h));
    }
  }
}

}  // namespace vlp
