#pragma once
// Per-robot matching of camera frames with yaw samples (issue 2 item 7, the
// single-LED paper's section 2.D.1). A frame needs the robot's yaw at the
// instant its LED was exposed; the yaw sensor publishes at its own rate and
// time stamps, so each frame is paired with yaw by one of three policies:
//
//   filter       the yaw sample nearest the exposure time, if it lies within
//                a maximum interval; the interval adapts (wider while frames
//                keep missing or fixes stall, narrower while they flow),
//                always within [filter_min_interval_ns, filter_max_interval_ns].
//   latest       the newest yaw sample at the moment the frame is processed
//                (the paper's asynchronous method): never waits.
//   interpolate  yaw interpolated at the exposure time between the samples
//                that bracket it, angles unwrapped across +-pi; waits at most
//                interpolate_max_wait_ns for the sample after the exposure,
//                then falls back to the newest sample and says so.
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

  // filter: the adaptive maximum interval between exposure and yaw sample.
  TimeNs filter_initial_interval_ns = 20'000'000;
  TimeNs filter_min_interval_ns = 5'000'000;
  TimeNs filter_max_interval_ns = 100'000'000;
  // A miss multiplies the interval by widen_factor; a match moves it towards
  // narrow_margin times the gap it matched across (but not below the minimum).
  double filter_widen_factor = 1.5;
  double filter_narrow_margin = 2.0;
  // Matched frames further apart than this count as a stall: widen once.
  TimeNs filter_stall_ns = 500'000'000;

  // interpolate: how long after the exposure time to wait for the next sample.
  TimeNs interpolate_max_wait_ns = 50'000'000;

  // How far back the history reaches behind the newest sample.
  TimeNs history_span_ns = 5'000'000'000;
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
  kNearest,         // filter: the nearest sample within the interval
  kLatest,          // latest: the newest sample when the frame was processed
  kInterpolated,    // interpolate: between the two bracketing samples
  kLatestFallback,  // interpolate: the wait ran out, newest sample used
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
  kNoYaw,            // no yaw sample has arrived yet
  kOutsideInterval,  // filter: nearest sample farther than the interval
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

  // Rejects non-finite yaw and time stamps earlier than the newest sample
  // (kOutOfOrder). A sample with the newest sample's time stamp replaces it.
  Status push_yaw(const YawSample& sample);

  // Queues a frame whose LED was exposed at exposure_t_ns and returns the
  // matches that are ready now (with `latest`, this frame's at once). When
  // max_pending frames already wait, the oldest is released unmatched
  // (kQueueFull) first.
  std::vector<SyncResult> request(FrameKey key, TimeNs exposure_t_ns);

  // Matches that are decided by the samples so far, in request order.
  std::vector<SyncResult> take_ready();

  // Also releases frames whose wait ran out by now_ns (filter: the interval
  // has passed; interpolate: the maximum wait has passed).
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

  // Tries to decide one pending frame; `now_ns` set means the wait may run out.
  std::optional<SyncResult> decide(const Pending& frame, std::optional<TimeNs> now_ns);
  std::optional<SyncResult> decide_filter(const Pending& frame, std::optional<TimeNs> now_ns);
  std::optional<SyncResult> decide_interpolate(const Pending& frame, std::optional<TimeNs> now_ns);
  SyncResult match_single(const Pending& frame, const YawSample& sample, SyncMethod method) const;
  SyncResult no_yaw(const Pending& frame) const;
  void adapt_filter(bool matched, TimeNs gap_ns, TimeNs exposure_t_ns);
  double rate_near(TimeNs t_ns) const;
  void prune();
  std::vector<SyncResult> release(std::optional<TimeNs> now_ns);

  SyncConfig config_;
  std::deque<YawSample> history_;  // strictly increasing t_ns
  std::deque<Pending> pending_;
  TimeNs filter_interval_ns_ = 0;
  std::optional<TimeNs> last_filter_match_t_ns_;
};

}  // namespace vlp
