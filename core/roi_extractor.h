#pragma once
// Robot side: find the LED regions of interest in a full rolling-shutter
// frame cheaply and follow them from frame to frame (the single-LED paper's
// initialisation + tracking). Runs on weak boards: a search reads the frame
// once at full resolution (block maximum into a decimated image) and labels
// only the decimated image; tracking reads only windows around the last ROIs.
//
// Not thread-safe: one extractor per camera stream, fed frames in order.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/expected.h"
#include "core/image.h"
#include "core/image_limits.h"
#include "core/pose.h"
#include "core/roi.h"

namespace vlp {

inline constexpr int kMaxRois = 32;
inline constexpr int kMaxDecimation = 16;
inline constexpr int kMaxFramesBeforeLost = 1000;

struct RoiExtractorConfig {
  // Block-maximum decimation of the full frame before labelling (search mode
  // and tracking windows). The maximum, not the mean, keeps thin bright
  // stripes and closes dark stripes up to decimation-1 rows.
  int decimation = 4;
  // A pixel is "light" when >= max(min_threshold, median + relative_threshold
  // * (peak - median)) of the decimated frame: absolute for dark ceilings,
  // relative so that bright ceilings and auto-exposure do not flood it.
  std::uint8_t min_threshold = 60;
  double relative_threshold = 0.35;
  // No light at all when peak - median of the frame is below this.
  int min_contrast = 40;
  // Accepted blob bounding boxes (full-frame pixels, larger side).
  int min_blob_size_px = 8;
  int max_blob_size_px = 512;
  // Larger side / smaller side; strip lights exceed it. Blobs touching the
  // frame edge are kept whatever their aspect (a cut-off disc looks narrow).
  double max_aspect_ratio = 2.0;
  // Dark gap between stripe bands of one disc, in full-frame rows: must
  // exceed half the longest stripe period (1.5 kHz at 20 us: 17 rows).
  int max_stripe_gap_rows = 24;
  // Margin added on every side of a blob's box, px and fraction of its size.
  int margin_px = 6;
  double margin_fraction = 0.02;
  int max_rois = 8;  // at most kMaxRois; largest blobs first
  // Tracking: a light is searched for within its last box shifted by its
  // last motion and grown by this many pixels on every side (1 rad/s at
  // 30 fps moves the image ~70 px per frame).
  int tracking_window_px = 96;
  // A tracked light unseen for this many frames in a row is dropped, and a
  // full search runs to find it again.
  int frames_before_lost = 3;
  // Full search every this many frames even while tracking, to pick up
  // lights that come on (or out from behind something) inside the view.
  int full_search_interval_frames = 15;
  // While tracking, the frame's outer band of this width is searched too:
  // a light entering the view does so across the sensor's edge, and waiting
  // for the next full search (up to half a second at 30 fps) would leave it
  // unreported in the frames where it is already whole. Wider than the
  // largest image motion per frame (~70 px at 1 rad/s); 0 disables.
  int entry_band_px = 96;
  // Tracking assumes the image moved little since the last frame. Frames
  // given with their time (extract(frame, t_ns)) further apart than this,
  // e.g. a camera paused while the robot drove to its next stop, start with
  // a full search: the old tracks may sit on other lights by then, and a
  // light now in the middle of the view would wait for the periodic search.
  TimeNs max_tracking_gap_ns = 150'000'000;
  // A light that reaches bloom_saturation_dn is a saturated core whose dim
  // bloom carries its stripes far beyond it (core/light_bloom.h): its box
  // grows to where the light falls to the frame's median + bloom_level_dn,
  // by at most twice the core's size per side (and never past
  // max_blob_size_px), so that the crop holds the bloom. 0 disables.
  int bloom_level_dn = 8;
  std::uint8_t bloom_saturation_dn = 250;
};

// Checks every field against its range; the message names the field.
Status validate(const RoiExtractorConfig& config);

// Frames larger than this are refused (no ROIs); see core/image_limits.h.
inline constexpr int kMaxFrameWidthPx = kMaxFrameSidePx;
inline constexpr int kMaxFrameHeightPx = kMaxFrameSidePx;

// Ok when `frame` is non-empty, within the limits above and kMaxFramePixels,
// stride >= width.
Status check_frame(const GrayImageView& frame);

class RoiExtractor {
 public:
  // An invalid config (see validate) is replaced by the defaults field by
  // field, so the robot keeps working; call validate() first to be told.
  explicit RoiExtractor(RoiExtractorConfig config = {});

  // ROIs (full-sensor pixels, inside the frame) of the lights in `frame`,
  // largest first. A frame that fails check_frame yields none and resets
  // tracking; so does a change of frame size. When tracking finds no light,
  // the same frame is searched in full.
  std::vector<Roi> extract(const GrayImageView& frame);
  // The same for a frame taken at t_ns (robot clock): a gap over
  // max_tracking_gap_ns since the previous timed frame, or time going
  // backwards, resets tracking first.
  std::vector<Roi> extract(const GrayImageView& frame, TimeNs t_ns);

  // True when the next extract() will search near the last ROIs only.
  bool tracking() const;
  // Forget all tracks: the next extract() is a full search.
  void reset();

  const RoiExtractorConfig& config() const { return config_; }

 private:
  struct Track {
    // Last blob box (full-frame, inclusive) and its last per-frame motion.
    int x_min = 0, y_min = 0, x_max = 0, y_max = 0;
    int dx_px = 0, dy_px = 0;
    int missed_frames = 0;
  };

  std::vector<Roi> search(const GrayImageView& frame);
  std::vector<Roi> track(const GrayImageView& frame, bool* lost_one);
  // New lights in the entry band that no track in `kept` covers.
  void add_entering(const GrayImageView& frame, std::vector<Track>& kept, std::vector<Roi>& rois);
  Roi roi_for(int x_min, int y_min, int x_max, int y_max, int width, int height) const;

  RoiExtractorConfig config_;
  std::vector<Track> tracks_;
  std::vector<std::uint8_t> decimated_;  // reused between frames
  std::vector<std::uint8_t> scratch_;    // one row of column maxima
  int frame_width_px_ = 0;
  int frame_height_px_ = 0;
  std::uint8_t threshold_ = 0;  // from the last full search
  std::uint8_t bloom_level_ = 0;  // from the last full search; 0: no bloom growth
  int frames_since_search_ = 0;
  std::optional<TimeNs> last_t_ns_;  // of the last timed frame
};

}  // namespace vlp
