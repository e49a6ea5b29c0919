#include "core/yaw_synchronizer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/time_range.h"

namespace vlp {
namespace {

std::string ns_text(TimeNs t_ns) { return std::to_string(t_ns) + " ns"; }

TimeNs abs_ns(TimeNs v) { return v < 0 ? -v : v; }

// Yaw at t between two samples, unwrapped: the shorter way round from a to b.
double interpolate_yaw(const YawSample& a, const YawSample& b, TimeNs t_ns) {
  if (b.t_ns == a.t_ns) return wrap_angle_rad(b.yaw_rad);
  const double delta = wrap_angle_rad(b.yaw_rad - a.yaw_rad);
  const double alpha =
      static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return wrap_angle_rad(a.yaw_rad + alpha * delta);
}

double slope_rad_per_s(const YawSample& a, const YawSample& b) {
  if (b.t_ns == a.t_ns) return 0.0;
  return wrap_angle_rad(b.yaw_rad - a.yaw_rad) / ns_to_s(b.t_ns - a.t_ns);
}

}  // namespace

const char* to_string(SyncPolicy policy) {
  switch (policy) {
    case SyncPolicy::kFilter: return "filter";
    case SyncPolicy::kLatest: return "latest";
    case SyncPolicy::kInterpolate: return "interpolate";
  }
  return "unknown";
}

Expected<SyncPolicy> parse_sync_policy(std::string_view text) {
  if (text == "filter") return SyncPolicy::kFilter;
  if (text == "latest") return SyncPolicy::kLatest;
  if (text == "interpolate") return SyncPolicy::kInterpolate;
  return make_error(ErrorCode::kInvalidArgument,
                    "sync policy '" + std::string(text) +
                        "' is not one of filter, latest, interpolate");
}

const char* to_string(SyncMethod method) {
  switch (method) {
    case SyncMethod::kNearest: return "nearest";
    case SyncMethod::kLatest: return "latest";
    case SyncMethod::kInterpolated: return "interpolated";
  }
  return "unknown";
}

const char* to_string(SyncFailure failure) {
  switch (failure) {
    case SyncFailure::kNoYaw: return "no_yaw";
    case SyncFailure::kNoSampleBefore: return "no_sample_before";
    case SyncFailure::kNoSampleAfter: return "no_sample_after";
    case SyncFailure::kGapTooWide: return "gap_too_wide";
    case SyncFailure::kOutsideInterval: return "outside_interval";
    case SyncFailure::kQueueFull: return "queue_full";
  }
  return "unknown";
}

Status validate(const SyncConfig& c) {
  auto bad = [](const std::string& what) { return make_error(ErrorCode::kInvalidArgument, what); };
  if (c.filter_min_interval_ns <= 0)
    return bad("sync filter_min_interval_ns " + ns_text(c.filter_min_interval_ns) + " must be > 0");
  if (c.filter_max_interval_ns < c.filter_min_interval_ns)
    return bad("sync filter_max_interval_ns " + ns_text(c.filter_max_interval_ns) +
               " is below filter_min_interval_ns " + ns_text(c.filter_min_interval_ns));
  if (c.filter_initial_interval_ns < c.filter_min_interval_ns ||
      c.filter_initial_interval_ns > c.filter_max_interval_ns)
    return bad("sync filter_initial_interval_ns " + ns_text(c.filter_initial_interval_ns) +
               " is outside [filter_min_interval_ns, filter_max_interval_ns]");
  if (!(c.filter_widen_factor > 1.0) || !std::isfinite(c.filter_widen_factor))
    return bad("sync filter_widen_factor " + std::to_string(c.filter_widen_factor) + " must be > 1");
  if (!(c.filter_narrow_margin >= 1.0) || !std::isfinite(c.filter_narrow_margin))
    return bad("sync filter_narrow_margin " + std::to_string(c.filter_narrow_margin) + " must be >= 1");
  if (c.filter_stall_ns <= 0) return bad("sync filter_stall_ns " + ns_text(c.filter_stall_ns) + " must be > 0");
  if (c.max_bracket_ns <= 0) return bad("sync max_bracket_ns " + ns_text(c.max_bracket_ns) + " must be > 0");
  if (c.max_hold_ns <= 0) return bad("sync max_hold_ns " + ns_text(c.max_hold_ns) + " must be > 0");
  const TimeNs widest = std::max({c.max_bracket_ns, c.max_hold_ns, c.filter_max_interval_ns});
  if (c.max_wait_ns < widest || c.max_wait_ns > kMaxSyncWaitNs)
    return bad("sync max_wait_ns " + ns_text(c.max_wait_ns) + " is outside [" + ns_text(widest) +
               " (the widest of max_bracket_ns, max_hold_ns, filter_max_interval_ns), " + ns_text(kMaxSyncWaitNs) + "]");
  if (c.max_history < 2 || c.max_history > kMaxYawHistory)
    return bad("sync max_history " + std::to_string(c.max_history) + " is outside [2, " +
               std::to_string(kMaxYawHistory) + "]");
  if (c.max_pending < 1 || c.max_pending > kMaxPendingSyncFrames)
    return bad("sync max_pending " + std::to_string(c.max_pending) + " is outside [1, " +
               std::to_string(kMaxPendingSyncFrames) + "]");
  for (const auto& [name, v] : {std::pair{"yaw_sensor_sigma_rad", c.yaw_sensor_sigma_rad},
                                std::pair{"yaw_rate_uncertainty_rad_per_s", c.yaw_rate_uncertainty_rad_per_s},
                                std::pair{"max_yaw_accel_rad_per_s2", c.max_yaw_accel_rad_per_s2}}) {
    if (!std::isfinite(v) || v < 0.0) return bad(std::string("sync ") + name + " " + std::to_string(v) + " must be finite and >= 0");
  }
  return Status::Ok();
}

Expected<YawSynchronizer> YawSynchronizer::create(const SyncConfig& config) {
  if (Status s = validate(config); !s) return s.error();
  return YawSynchronizer(config);
}

YawSynchronizer::YawSynchronizer(const SyncConfig& config)
    : config_(config), filter_interval_ns_(config.filter_initial_interval_ns) {}

std::optional<YawSample> YawSynchronizer::newest() const {
  if (history_.empty()) return std::nullopt;
  return history_.back();
}

Status YawSynchronizer::push_yaw(const YawSample& sample) {
  if (Status s = check_time_range("yaw sample", sample.t_ns); !s) return s;
  if (!std::isfinite(sample.yaw_rad))
    return make_error(ErrorCode::kInvalidArgument,
                      "yaw sample at t_ns " + std::to_string(sample.t_ns) + " has non-finite yaw_rad " +
                          std::to_string(sample.yaw_rad));
  if (!history_.empty() && sample.t_ns < history_.back().t_ns)
    return make_error(ErrorCode::kOutOfOrder,
                      "yaw sample t_ns " + std::to_string(sample.t_ns) + " is before the previous sample's " +
                          std::to_string(history_.back().t_ns));
  const YawSample wrapped{sample.t_ns, wrap_angle_rad(sample.yaw_rad)};
  if (!history_.empty() && sample.t_ns == history_.back().t_ns) {
    history_.back() = wrapped;
  } else {
    history_.push_back(wrapped);
  }
  prune();
  return Status::Ok();
}

void YawSynchronizer::prune() {
  while (history_.size() > config_.max_history) {
    history_.pop_front();
    history_pruned_ = true;
  }
}

std::vector<SyncResult> YawSynchronizer::request(FrameKey key, TimeNs exposure_t_ns) {
  if (pending_.size() >= config_.max_pending) {
    // Release the oldest undecided frame rather than grow: a robot that sends
    // frames but no yaw must not make us buffer without bound.
    for (Pending& p : pending_) {
      if (p.result) continue;
      p.result = failure(p, SyncFailure::kQueueFull,
                         "released unmatched: " + std::to_string(config_.max_pending) +
                             " frames were waiting for yaw (max_pending)");
      break;
    }
  }
  pending_.push_back(Pending{key, exposure_t_ns, std::nullopt});
  return release(std::nullopt);
}

std::vector<SyncResult> YawSynchronizer::take_ready() { return release(std::nullopt); }

std::vector<SyncResult> YawSynchronizer::expire(TimeNs now_ns) { return release(now_ns); }

std::vector<SyncResult> YawSynchronizer::release(std::optional<TimeNs> now_ns) {
  // Strictly in request order: the filter adapts with every decision, so the
  // order of decisions must be the frames' order, not the order in which the
  // samples that decide them happened to arrive.
  std::vector<SyncResult> out;
  while (!pending_.empty()) {
    Pending& front = pending_.front();
    if (!front.result) front.result = decide(front, now_ns);
    if (!front.result) break;
    out.push_back(std::move(*front.result));
    pending_.pop_front();
  }
  return out;
}

YawSynchronizer::Neighbours YawSynchronizer::neighbours(TimeNs t_ns) const {
  Neighbours n;
  const auto after = std::lower_bound(history_.begin(), history_.end(), t_ns,
                                      [](const YawSample& s, TimeNs v) { return s.t_ns < v; });
  if (after != history_.end()) n.after = &*after;
  if (after != history_.end() && after->t_ns == t_ns) {
    n.before = &*after;
  } else if (after != history_.begin()) {
    n.before = &*(after - 1);
  }
  return n;
}

std::optional<SyncResult> YawSynchronizer::decide(const Pending& frame, std::optional<TimeNs> now_ns) {
  const Neighbours n = neighbours(frame.exposure_t_ns);
  // The stream has not passed the exposure: a sample that bears on it may
  // still come, until the wait runs out.
  const bool waited_out = now_ns && elapsed_ns(*now_ns, frame.exposure_t_ns) >= config_.max_wait_ns;
  if (n.after == nullptr && !waited_out) return std::nullopt;
  if (history_.empty()) {
    return failure(frame, SyncFailure::kNoYaw,
                   "no yaw sample had arrived for the frame exposed at t_ns " + std::to_string(frame.exposure_t_ns));
  }
  if (n.before == nullptr) {
    const TimeNs first = history_.front().t_ns;
    return failure(frame, SyncFailure::kNoSampleBefore,
                   "no yaw sample at or before the exposure at t_ns " + std::to_string(frame.exposure_t_ns) +
                       (history_pruned_ ? ": the history of " + std::to_string(config_.max_history) +
                                              " samples reaches back only to t_ns " + std::to_string(first)
                                        : ": the yaw stream starts " + ns_text(first - frame.exposure_t_ns) +
                                              " after it"));
  }
  switch (config_.policy) {
    case SyncPolicy::kInterpolate: return decide_interpolate(frame, n);
    case SyncPolicy::kFilter: return decide_filter(frame, n);
    case SyncPolicy::kLatest: return decide_latest(frame, n);
  }
  return failure(frame, SyncFailure::kNoYaw, "unknown sync policy");
}

SyncResult YawSynchronizer::failure(const Pending& frame, SyncFailure why, std::string message) const {
  return SyncResult{frame.key, frame.exposure_t_ns, std::nullopt, why, std::move(message)};
}

SyncResult YawSynchronizer::match_single(const Pending& frame, const YawSample& sample,
                                         SyncMethod method) const {
  YawMatch m;
  m.yaw_rad = sample.yaw_rad;
  m.gap_ns = abs_ns(sample.t_ns - frame.exposure_t_ns);
  m.yaw_rate_rad_per_s = rate_near(frame.exposure_t_ns);
  m.method = method;
  const double turned = (std::abs(m.yaw_rate_rad_per_s) + config_.yaw_rate_uncertainty_rad_per_s) *
                        ns_to_s(m.gap_ns);
  m.yaw_sigma_rad = std::hypot(config_.yaw_sensor_sigma_rad, turned);
  return SyncResult{frame.key, frame.exposure_t_ns, m, SyncFailure::kNoYaw, {}};
}

SyncResult YawSynchronizer::decide_latest(const Pending& frame, const Neighbours& n) const {
  const TimeNs age = frame.exposure_t_ns - n.before->t_ns;
  if (age > config_.max_hold_ns) {
    return failure(frame, SyncFailure::kOutsideInterval,
                   "newest yaw sample at or before the exposure at t_ns " + std::to_string(frame.exposure_t_ns) +
                       " is " + ns_text(age) + " old, more than max_hold_ns " + ns_text(config_.max_hold_ns));
  }
  return match_single(frame, *n.before, SyncMethod::kLatest);
}

SyncResult YawSynchronizer::decide_filter(const Pending& frame, const Neighbours& n) {
  const TimeNs t = frame.exposure_t_ns;
  if (last_filter_match_t_ns_ && t - *last_filter_match_t_ns_ > config_.filter_stall_ns &&
      filter_interval_ns_ < config_.filter_max_interval_ns) {
    // Fixes stalled: let more distant samples in, trading sync quality for
    // continuity (the paper's adaptive relaxation).
    adapt_filter(false, 0, t);
  }
  const YawSample* nearest = n.before;
  if (n.after != nullptr && n.after->t_ns - t < t - n.before->t_ns) nearest = n.after;
  const TimeNs gap = abs_ns(nearest->t_ns - t);
  if (gap > filter_interval_ns_) {
    SyncResult miss = failure(frame, SyncFailure::kOutsideInterval,
                              "nearest yaw sample is " + ns_text(gap) + " from the exposure at t_ns " +
                                  std::to_string(t) + ", beyond the filter interval " +
                                  ns_text(filter_interval_ns_));
    adapt_filter(false, gap, t);
    return miss;
  }
  SyncResult hit = match_single(frame, *nearest, SyncMethod::kNearest);
  adapt_filter(true, gap, t);
  return hit;
}

void YawSynchronizer::adapt_filter(bool matched, TimeNs gap_ns, TimeNs exposure_t_ns) {
  const auto clamp = [this](double v) {
    return static_cast<TimeNs>(std::clamp(v, static_cast<double>(config_.filter_min_interval_ns),
                                          static_cast<double>(config_.filter_max_interval_ns)));
  };
  if (!matched) {
    filter_interval_ns_ = clamp(static_cast<double>(filter_interval_ns_) * config_.filter_widen_factor);
    return;
  }
  last_filter_match_t_ns_ = exposure_t_ns;
  // Flowing: tighten halfway towards a margin over the gap just seen, so the
  // interval follows the sensor's real spacing instead of collapsing.
  const double target = config_.filter_narrow_margin * static_cast<double>(gap_ns);
  if (target < static_cast<double>(filter_interval_ns_)) {
    filter_interval_ns_ = clamp(0.5 * (static_cast<double>(filter_interval_ns_) + target));
  }
}

SyncResult YawSynchronizer::decide_interpolate(const Pending& frame, const Neighbours& n) const {
  const TimeNs t = frame.exposure_t_ns;
  if (n.before == n.after) return match_single(frame, *n.before, SyncMethod::kInterpolated);
  if (n.after == nullptr) {
    return failure(frame, SyncFailure::kNoSampleAfter,
                   "no yaw sample after the exposure at t_ns " + std::to_string(t) + " within max_wait_ns " +
                       ns_text(config_.max_wait_ns) + " (the newest is " + ns_text(t - n.before->t_ns) +
                       " before it): interpolation would be extrapolation");
  }
  const YawSample& a = *n.before;
  const YawSample& b = *n.after;
  if (b.t_ns - a.t_ns > config_.max_bracket_ns) {
    return failure(frame, SyncFailure::kGapTooWide,
                   "the yaw samples around the exposure at t_ns " + std::to_string(t) + " are " +
                       ns_text(t - a.t_ns) + " before and " + ns_text(b.t_ns - t) + " after it, " +
                       ns_text(b.t_ns - a.t_ns) + " apart, more than max_bracket_ns " +
                       ns_text(config_.max_bracket_ns) + ": the robot may have turned in between");
  }
  YawMatch m;
  m.yaw_rad = interpolate_yaw(a, b, t);
  m.gap_ns = b.t_ns - a.t_ns;
  m.yaw_rate_rad_per_s = slope_rad_per_s(a, b);
  m.method = SyncMethod::kInterpolated;
  const double h1 = ns_to_s(t - a.t_ns), h2 = ns_to_s(b.t_ns - t);
  m.yaw_sigma_rad = std::hypot(config_.yaw_sensor_sigma_rad, 0.5 * config_.max_yaw_accel_rad_per_s2 * h1 * h2);
  return SyncResult{frame.key, t, m, SyncFailure::kNoYaw, {}};
}

double YawSynchronizer::rate_near(TimeNs t_ns) const {
  if (history_.size() < 2) return 0.0;
  auto after = std::lower_bound(history_.begin(), history_.end(), t_ns,
                                [](const YawSample& s, TimeNs v) { return s.t_ns < v; });
  if (after == history_.end()) after = history_.end() - 1;
  if (after == history_.begin()) after = history_.begin() + 1;
  return slope_rad_per_s(*(after - 1), *after);
}

std::optional<double> YawSynchronizer::yaw_at(TimeNs t_ns) const {
  if (history_.empty() || t_ns < history_.front().t_ns || t_ns > history_.back().t_ns) return std::nullopt;
  const auto after = std::lower_bound(history_.begin(), history_.end(), t_ns,
                                      [](const YawSample& s, TimeNs v) { return s.t_ns < v; });
  if (after->t_ns == t_ns || after == history_.begin()) return after->yaw_rad;
  return interpolate_yaw(*(after - 1), *after, t_ns);
}

}  // namespace vlp
