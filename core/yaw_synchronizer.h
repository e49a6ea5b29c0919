#pragma once
// Per-robot matching of camera frames with yaw samples (issue 2 item 7, the
// single-LED paper's section 2.D.1). A frame needs the robot's yaw at the
// instant its LED was exposed; the yaw sensor publishes at its own rate and
// time stamps, so each frame is paired with yaw by one of three policies:
//
//   interpolate  yaw interpolated at the exposure between the two samples
//                that bracket it, angles unwrapped across +-pi, only when
//                those samples are at most max_bracket_ns apart.
//   filter       the sample nearest the exposure, if it lies within a maximum
//                interval; the interval adapts (wider while frames keep
//                missing or fixes stall, narrower while they flow), always
//                within [filter_min_interval_ns, filter_max_interval_ns].
//   latest       the newest sample at or before the exposure (a zero-order
//                hold, the paper's asynchronous method), at most max_hold_ns
//                old.
//
// The rule that makes answers independent of arrival timing (issue 12): a
// match is a function of the recorded samples alone, never of when they
// arrived. A frame is decided once the yaw stream has passed its exposure
// (a sample at or after it has arrived: every sample that bears on the
// frame is then known), and frames are decided in request order, so the
// filter's adaptation sees the same sequence however the inputs were
// batched. Only when the stream has not passed the exposure by max_wait_ns
// of robot time does the frame's wait run out; it is then decided with the
// samples at hand, which gives the same answer as long as every sample
// arrives within max_wait_ns minus the policy's bound of its own stamp.
// A frame is never matched with a sample beyond the policy's bound, never
// by extrapolation past the newest sample, and never across a gap in the
// stream: it is refused with the reason and the distances instead.
//
// Shaped like Cartographer's per-sensor time-ordered queues: yaw samples
// enter in time order (push_yaw), frames are requested with their exposure
// time (request), and matches come out as values, in request order
// (take_ready, expire). The caller decides what "now" is (a server timer, or
// replay's merged clock), so the class holds no clock.
//
// Thread safety: none. One instance per robot, fed from one strand/thread.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"
#include "core/pose.h"

namespace vlp {

// Samples kept for matching; older ones are dropped first.
inline constexpr std::size_t kMaxYawHistory = 4096;
// Frames waiting for a yaw sample; a request beyond this releases the oldest.
inline constexpr std::size_t kMaxPendingSyncFrames = 256;
// The longest a frame may be configured to wait for yaw (SyncConfig::max_wait_ns).
inline constexpr TimeNs kMaxSyncWaitNs = 10'000'000'000;

enum class SyncPolicy { kFilter, kLatest, kInterpolate };

const char* to_string(SyncPolicy policy);
// "filter", "latest" or "interpolate".
Expected<SyncPolicy> parse_sync_policy(std::string_view text);

struct YawSample {
  TimeNs t_ns = 0;
  double yaw_rad = 0.0;
};

// The caller's name for a frame (replay: its index; server: a sequence number).
using FrameKey = std::uint64_t;

struct SyncConfig {
  SyncPolicy policy = SyncPolicy::kInterpolate;

  // interpolate: the samples around the exposure may be at most this far
  // apart; a wider gap may hide a turn, and the frame is refused.
  TimeNs max_bracket_ns = 100'000'000;
  // latest: the newest sample at or before the exposure may be at most this old.
  TimeNs max_hold_ns = 50'000'000;

  // filter: the adaptive maximum interval between exposure and yaw sample.
  TimeNs filter_initial_interval_ns = 20'000'000;
  TimeNs filter_min_interval_ns = 5'000'000;
  TimeNs filter_max_interval_ns = 50'000'000;
  // A miss multiplies the interval by widen_factor; a match moves it towards
  // narrow_margin times the gap it matched across (but not below the minimum).
  double filter_widen_factor = 1.5;
  double filter_narrow_margin = 2.0;
  // Matched frames further apart than this count as a stall: widen once.
  TimeNs filter_stall_ns = 500'000'000;

  // How long (robot clock) past its exposure a frame waits for the yaw
  // stream to pass it before it is decided with the samples at hand. At
  // least every policy bound above; the margin beyond them is the lateness
  // of a sample (held on board, queued on the network) that still counts.
  TimeNs max_wait_ns = 250'000'000;

  std::size_t max_history = kMaxYawHistory;          // <= kMaxYawHistory
  std::size_t max_pending = kMaxPendingSyncFrames;   // <= kMaxPendingSyncFrames

  // Uncertainty model for a match: the sensor's own noise, plus the yaw the
  // robot may have turned across the gap. For a single sample:
  //   sigma^2 = sensor^2 + ((|rate| + rate_uncertainty) * gap_s)^2
  // where rate is the yaw rate estimated from the history. For an
  // interpolation between samples h1 and h2 seconds away the error of a
  // linear interpolant is bounded by accel * h1 * h2 / 2:
  //   sigma^2 = sensor^2 + (max_yaw_accel * h1 * h2 / 2)^2
  double yaw_sensor_sigma_rad = 0.3 * 3.14159265358979323846 / 180.0;
  double yaw_rate_uncertainty_rad_per_s = 0.1;
  double max_yaw_accel_rad_per_s2 = 3.0;
};

// Checks every field (positive times, min <= initial <= max, factors > 1,
// limits within the named maxima). The message names the field and value.
Status validate(const SyncConfig& config);

// How a yaw was obtained.
enum class SyncMethod {
  kNearest,       // filter: the nearest sample within the interval
  kLatest,        // latest: the newest sample at or before the exposure
  kInterpolated,  // interpolate: between the two bracketing samples (or one exactly at it)
};
const char* to_string(SyncMethod method);

struct YawMatch {
  double yaw_rad = 0.0;          // wrapped to (-pi, pi]
  double yaw_sigma_rad = 0.0;    // 1 sigma, grows with gap_ns (see SyncConfig)
  // Time span matched across: |sample - exposure| for a single sample, the
  // width of the bracketing pair for an interpolation.
  TimeNs gap_ns = 0;
  // Yaw rate around the exposure time from the history (0 with one sample);
  // lets the caller shift the yaw to other rows of the same frame.
  double yaw_rate_rad_per_s = 0.0;
  SyncMethod method = SyncMethod::kNearest;
};

enum class SyncFailure {
  kNoYaw,            // no yaw sample has arrived at all
  kNoSampleBefore,   // none at or before the exposure (the stream starts after it,
                     // or the bounded history no longer reaches back to it)
  kNoSampleAfter,    // interpolate: the wait ran out before a sample after the exposure
  kGapTooWide,       // interpolate: the bracketing samples are over max_bracket_ns apart
  kOutsideInterval,  // filter / latest: the sample is beyond the interval / max_hold_ns
  kQueueFull,        // released early because too many frames were pending
};
const char* to_string(SyncFailure failure);

struct SyncResult {
  FrameKey key = 0;
  TimeNs exposure_t_ns = 0;
  std::optional<YawMatch> match;  // set on success
  SyncFailure failure = SyncFailure::kNoYaw;  // meaningful when !match
  std::string message;                        // why, with the values, on failure
};

class YawSynchronizer {
 public:
  // The config must pass validate(); create() checks it.
  static Expected<YawSynchronizer> create(const SyncConfig& config);

  // Rejects non-finite yaw, time stamps outside +-2^62 ns
  // (kInvalidArgument, core/time_range.h) and time stamps earlier than the
  // newest sample (kOutOfOrder). A sample with the newest sample's time stamp replaces it.
  // The history keeps the newest max_history samples.
  Status push_yaw(const YawSample& sample);

  // Queues a frame whose LED was exposed at exposure_t_ns and returns the
  // matches that are ready now. When max_pending frames already wait, the
  // oldest is released unmatched (kQueueFull) first.
  std::vector<SyncResult> request(FrameKey key, TimeNs exposure_t_ns);

  // Matches that are decided by the samples so far, in request order.
  std::vector<SyncResult> take_ready();

  // Also decides frames whose wait ran out by now_ns (exposure + max_wait_ns).
  std::vector<SyncResult> expire(TimeNs now_ns);

  // Yaw interpolated at t_ns from the history (unwrapped), for callers that
  // need yaw at another row of an already matched frame. nullopt outside the
  // history.
  std::optional<double> yaw_at(TimeNs t_ns) const;

  const SyncConfig& config() const { return config_; }
  TimeNs filter_interval_ns() const { return filter_interval_ns_; }
  std::size_t pending() const { return pending_.size(); }
  std::size_t history_size() const { return history_.size(); }
  std::optional<YawSample> newest() const;

 private:
  explicit YawSynchronizer(const SyncConfig& config);

  struct Pending {
    FrameKey key = 0;
    TimeNs exposure_t_ns = 0;
    std::optional<SyncResult> result;  // decided, waiting for frames ahead
  };

  // The samples around one exposure: the newest at or before it and the
  // oldest at or after it (the same sample when one lies exactly on it).
  struct Neighbours {
    const YawSample* before = nullptr;
    const YawSample* after = nullptr;
  };
  Neighbours neighbours(TimeNs t_ns) const;
  // Decides one pending frame, or nullopt while it must wait; `now_ns` set
  // means the wait may have run out.
  std::optional<SyncResult> decide(const Pending& frame, std::optional<TimeNs> now_ns);
  SyncResult decide_filter(const Pending& frame, const Neighbours& n);
  SyncResult decide_interpolate(const Pending& frame, const Neighbours& n) const;
  SyncResult decide_latest(const Pending& frame, const Neighbours& n) const;
  SyncResult match_single(const Pending& frame, const YawSample& sample, SyncMethod method) const;
  SyncResult failure(const Pending& frame, SyncFailure why, std::string message) const;
  void adapt_filter(bool matched, TimeNs gap_ns, TimeNs exposure_t_ns);
  double rate_near(TimeNs t_ns) const;
  void prune();
  std::vector<SyncResult> release(std::optional<TimeNs> now_ns);

  SyncConfig config_;
  std::deque<YawSample> history_;  // strictly increasing t_ns
  bool history_pruned_ = false;    // older samples were dropped for max_history
  std::deque<Pending> pending_;
  TimeNs filter_interval_ns_ = 0;
  std::optional<TimeNs> last_filter_match_t_ns_;
};

}  // namespace vlp
