#include "core/robot_localizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/multi_led_solver.h"
#include "core/single_led_solver.h"
#include "core/time_range.h"

namespace vlp {
namespace {

bool usable(const DecodedLight& light, const LedMap* map, double min_confidence) {
  return light.detection.kind == LightKind::kModulated && light.detection.led_id && map != nullptr &&
         map->find(*light.detection.led_id) != nullptr && light.detection.confidence >= min_confidence;
}

std::vector<std::size_t> usable_lights(const FrameObservation& frame, const LedMap* map, double min_confidence) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < frame.lights.size(); ++i) {
    if (usable(frame.lights[i], map, min_confidence)) out.push_back(i);
  }
  return out;
}

// Why a frame without a usable light gave no fix, most specific first.
NoFix explain_no_light(const FrameObservation& frame, const LedMap* map) {
  bool ambiguous = false, unknown = false, cut_off = false, weak = false;
  for (const DecodedLight& l : frame.lights) {
    ambiguous |= l.id_outcome == IdOutcome::kAmbiguous;
    cut_off |= l.detection.kind == LightKind::kCutOff;
    if (l.detection.kind != LightKind::kModulated) continue;
    if (!l.detection.led_id || map == nullptr || map->find(*l.detection.led_id) == nullptr) {
      unknown |= l.id_outcome != IdOutcome::kAmbiguous;
    } else {
      weak = true;  // identified, but below min_confidence
    }
  }
  const std::string n = std::to_string(frame.lights.size());
  if (ambiguous) return {NoFixReason::kAmbiguous, "a light's frequency matched more than one LED"};
  if (unknown) return {NoFixReason::kUnknownLed, "modulated light(s) whose frequency matched no LED of the map"};
  if (weak) return {NoFixReason::kUnknownLed, "identified light(s) below the minimum decoder confidence"};
  if (cut_off) return {NoFixReason::kCutOff, "the only LEDs in view are cut off by the crop or sensor edge"};
  return {NoFixReason::kNoLed, "no LED of the system among " + n + " light(s) in view"};
}

}  // namespace

const char* to_string(NoFixReason reason) {
  switch (reason) {
    case NoFixReason::kNoLed: return "no_led";
    case NoFixReason::kUnknownLed: return "unknown_led";
    case NoFixReason::kAmbiguous: return "ambiguous";
    case NoFixReason::kCutOff: return "cut_off";
    case NoFixReason::kNoYaw: return "no_yaw";
    case NoFixReason::kSolverFailed: return "solver_failed";
    case NoFixReason::kNoMap: return "no_map";
  }
  return "unknown";
}

const char* to_string(FixSource source) {
  switch (source) {
    case FixSource::kVlp: return "vlp";
    case FixSource::kOdom: return "odom";
  }
  return "unknown";
}

Status validate(const LocalizerConfig& c) {
  if (Status s = validate(c.camera); !s) return s;
  if (Status s = validate(c.mount); !s) return s;
  if (Status s = validate(c.sync); !s) return s;
  if (Status s = validate(c.odometry); !s) return s;
  if (c.floor) {
    if (Status s = validate(*c.floor); !s) return s;
  }
  if (!c.use_diameter && !c.floor)
    return make_error(ErrorCode::kInvalidArgument, "localizer use_diameter is off and no floor is set: no depth");
  if (c.max_pending < 1 || c.max_pending > kMaxPendingLocalizerFrames)
    return make_error(ErrorCode::kInvalidArgument, "localizer max_pending " + std::to_string(c.max_pending) +
                                                       " is outside [1, " +
                                                       std::to_string(kMaxPendingLocalizerFrames) + "]");
  const YawBiasConfig& b = c.yaw_bias;
  if (!(b.gain > 0.0 && b.gain <= 1.0))
    return make_error(ErrorCode::kInvalidArgument, "yaw_bias gain " + std::to_string(b.gain) + " is outside (0, 1]");
  if (!std::isfinite(b.max_fix_yaw_sigma_rad) || !std::isfinite(b.max_bias_rad) || b.min_fixes < 1)
    return make_error(ErrorCode::kInvalidArgument, "yaw_bias limits must be finite and min_fixes >= 1");
  if (!std::isfinite(c.min_confidence))
    return make_error(ErrorCode::kInvalidArgument, "localizer min_confidence must be finite");
  if (!std::isfinite(c.hint.radius_m) || c.hint.radius_m < 0.0)
    return make_error(ErrorCode::kInvalidArgument,
                      "localizer hint radius_m " + std::to_string(c.hint.radius_m) + " must be finite and >= 0");
  if (c.hint.max_age_ns < 0 || c.hint.max_age_ns > kMaxHintAgeNs)
    return make_error(ErrorCode::kInvalidArgument, "localizer hint max_age_ns " + std::to_string(c.hint.max_age_ns) +
                                                       " is outside [0, " + std::to_string(kMaxHintAgeNs) + "]");
  if (Status s = validate(c.mount_calibration); !s) return s;
  const LightAssemblyConfig& a = c.assembly;
  if (!(a.duplicate_distance_fraction > 0.0 && a.duplicate_distance_fraction <= 1.0))
    return make_error(ErrorCode::kInvalidArgument, "localizer duplicate_distance_fraction " +
                                                       std::to_string(a.duplicate_distance_fraction) +
                                                       " is outside (0, 1]");
  return Status::Ok();
}

Status validate(const RobotLearning& l) {
  if (Status s = validate(l.mount); !s) return s;
  if (!std::isfinite(l.yaw_bias_rad) || std::abs(l.yaw_bias_rad) > 3.14159265358979323846 || l.yaw_bias_fixes < 0)
    return make_error(ErrorCode::kInvalidArgument, "learnt yaw bias " + std::to_string(l.yaw_bias_rad) + " rad over " +
                                                       std::to_string(l.yaw_bias_fixes) + " fixes is out of range");
  return Status::Ok();
}

RobotLearning RobotLocalizer::learning() const {
  return RobotLearning{mount_calibration_.state(), yaw_bias_rad_, yaw_bias_fixes_};
}

Status RobotLocalizer::restore(const RobotLearning& learning) {
  if (Status s = validate(learning); !s) return s;
  if (Status s = mount_calibration_.restore(learning.mount); !s) return s;
  yaw_bias_rad_ = learning.yaw_bias_rad;
  yaw_bias_fixes_ = learning.yaw_bias_fixes;
  return Status::Ok();
}

Expected<RobotLocalizer> RobotLocalizer::create(const LocalizerConfig& config, std::shared_ptr<const LedMap> map) {
  if (Status s = validate(config); !s) return s.error();
  auto sync = YawSynchronizer::create(config.sync);
  if (!sync) return sync.error();
  auto odometry = DeadReckoning::create(config.odometry);
  if (!odometry) return odometry.error();
  auto mount = MountCalibration::create(config.mount_calibration);
  if (!mount) return mount.error();
  return RobotLocalizer(config, std::move(sync).value(), std::move(odometry).value(), std::move(mount).value(),
                        std::move(map));
}

RobotLocalizer::RobotLocalizer(const LocalizerConfig& config, YawSynchronizer sync, DeadReckoning odometry,
                               MountCalibration mount_calibration, std::shared_ptr<const LedMap> map)
    : config_(config),
      sync_(std::move(sync)),
      odometry_(std::move(odometry)),
      mount_calibration_(std::move(mount_calibration)),
      map_(std::move(map)) {}

void RobotLocalizer::set_map(std::shared_ptr<const LedMap> map) { map_ = std::move(map); }

Status RobotLocalizer::add_yaw(const YawSample& sample) {
  if (Status s = sync_.push_yaw(sample); !s) return s;
  absorb(sync_.take_ready());
  return Status::Ok();
}

Status RobotLocalizer::add_odometry(const OdomSample& sample) { return odometry_.add(sample); }

Expected<FrameKey> RobotLocalizer::add_frame(FrameLights frame) {
  if (Status s = check_time_range("frame", frame.t_ns); !s) return s.error();
  if (last_frame_t_ns_ && frame.t_ns < *last_frame_t_ns_)
    return make_error(ErrorCode::kOutOfOrder, "frame t_ns " + std::to_string(frame.t_ns) +
                                                  " is before the previous frame's " +
                                                  std::to_string(*last_frame_t_ns_));
  constexpr std::size_t kMaxLights = kMaxCropsPerFrame * static_cast<std::size_t>(kMaxLightsPerCrop);
  if (frame.lights.size() > kMaxLights || frame.crop_errors.size() > kMaxCropsPerFrame)
    return make_error(ErrorCode::kLimitExceeded, "frame at t_ns " + std::to_string(frame.t_ns) + " has " +
                                                     std::to_string(frame.lights.size()) + " lights and " +
                                                     std::to_string(frame.crop_errors.size()) +
                                                     " crop errors, more than " + std::to_string(kMaxLights) +
                                                     " / " + std::to_string(kMaxCropsPerFrame));
  if (pending_.size() >= config_.max_pending) {
    // Answer the oldest frame now rather than queue without bound: its wait
    // for yaw and odometry is cut short, as if max_wait_ns had passed.
    const Pending& oldest = pending_.front();
    const TimeNs last_row_ns = oldest.assembled ? oldest.odometry_needed_t_ns : oldest.lights.t_ns + readout_ns();
    std::vector<LocalizerOutput> forced = drain(offset_ns(last_row_ns, config_.sync.max_wait_ns));
    for (LocalizerOutput& o : forced) early_.push_back(std::move(o));
  }
  last_frame_t_ns_ = frame.t_ns;
  const FrameKey key = next_key_++;
  Pending p;
  p.key = key;
  p.lights = std::move(frame);
  pending_.push_back(std::move(p));
  return key;
}

TimeNs RobotLocalizer::readout_ns() const {
  return s_to_ns(config_.camera.height_px * config_.camera.line_time_s + config_.camera.exposure_s);
}

std::optional<PositionHint> RobotLocalizer::hint_for(TimeNs frame_t_ns) const {
  if (config_.hint.radius_m <= 0.0 || !last_vlp_fix_) return std::nullopt;
  const TimeNs age = frame_t_ns - last_vlp_fix_->t_ns;
  if (age < 0 || age > config_.hint.max_age_ns) return std::nullopt;
  return PositionHint{Eigen::Vector2d(last_vlp_fix_->pose.x_m, last_vlp_fix_->pose.y_m), config_.hint.radius_m};
}

void RobotLocalizer::assemble(Pending& p) {
  // Only now, with every earlier frame answered, is the hint this frame's
  // own: the last fix before it in frame order, however inputs arrived.
  const TimeNs t = p.lights.t_ns;
  p.frame = assemble_frame(std::move(p.lights), config_.camera, map_.get(), config_.assembly, hint_for(t));
  p.lights = FrameLights{};
  p.assembled = true;
  const std::vector<std::size_t> lights = usable_lights(p.frame, map_.get(), config_.min_confidence);
  p.needs_yaw = !lights.empty();
  p.odometry_needed_t_ns = p.frame.t_ns;
  for (std::size_t i : lights) p.odometry_needed_t_ns = std::max(p.odometry_needed_t_ns, p.frame.lights[i].exposure_t_ns);
  if (p.needs_yaw) absorb(sync_.request(p.key, p.frame.lights[lights.front()].exposure_t_ns));
}

void RobotLocalizer::absorb(std::vector<SyncResult> results) {
  for (SyncResult& r : results) {
    for (Pending& p : pending_) {
      if (p.key == r.key && p.needs_yaw && !p.sync) {
        p.sync = std::move(r);
        break;
      }
    }
  }
}

bool RobotLocalizer::ready(const Pending& p) const {
  if (!p.assembled || (p.needs_yaw && !p.sync)) return false;
  // A robot without wheel odometry never makes a frame wait for it.
  const std::optional<TimeNs> newest = odometry_.newest_t_ns();
  return !newest || p.odometry_waited_out || *newest >= p.odometry_needed_t_ns;
}

std::vector<LocalizerOutput> RobotLocalizer::take_outputs() { return drain(std::nullopt); }

std::vector<LocalizerOutput> RobotLocalizer::expire(TimeNs now_ns) { return drain(now_ns); }

std::vector<LocalizerOutput> RobotLocalizer::drain(std::optional<TimeNs> now_ns) {
  std::vector<LocalizerOutput> out = std::move(early_);
  early_.clear();
  while (!pending_.empty()) {
    Pending& front = pending_.front();
    if (!front.assembled) assemble(front);
    if (now_ns) {
      if (front.needs_yaw && !front.sync) absorb(sync_.expire(*now_ns));
      if (elapsed_ns(*now_ns, front.odometry_needed_t_ns) >= config_.sync.max_wait_ns) front.odometry_waited_out = true;
    }
    if (!ready(front)) break;
    out.push_back(solve(front));
    pending_.pop_front();
  }
  return out;
}

LocalizerOutput RobotLocalizer::solve(Pending& frame) {
  std::variant<Fix, NoFix> vlp = solve_vlp(frame);
  if (std::holds_alternative<NoFix>(vlp)) vlp = carry_forward(frame, std::get<NoFix>(std::move(vlp)));
  return LocalizerOutput{frame.frame.t_ns, frame.key, std::move(vlp), std::move(frame.frame)};
}

RobotLocalizer::Motion RobotLocalizer::motion_at(TimeNs t_ns, const Pose2& pose) const {
  // 50 ms either side: long against odometry's quantisation, short against a
  // stop. (Not the yaw sensor's rate at the match: over two samples a few ms
  // apart its noise alone is tenths of a radian per second.)
  constexpr TimeNs kHalfWindowNs = 50'000'000;
  // A last fix further back says nothing about the motion now.
  constexpr TimeNs kMaxFixStepNs = 1'000'000'000;
  Motion m;
  if (auto rel = odometry_.relative_motion(t_ns - kHalfWindowNs, t_ns + kHalfWindowNs)) {
    const double window_s = ns_to_s(2 * kHalfWindowNs);
    m.speed_mps = std::hypot(rel->x_m, rel->y_m) / window_s;
    m.yaw_rate_rad_per_s = rel->yaw_rad / window_s;
  } else if (last_vlp_fix_ && t_ns > last_vlp_fix_->t_ns && t_ns - last_vlp_fix_->t_ns <= kMaxFixStepNs) {
    const double dt_s = ns_to_s(t_ns - last_vlp_fix_->t_ns);
    m.speed_mps = std::hypot(pose.x_m - last_vlp_fix_->pose.x_m, pose.y_m - last_vlp_fix_->pose.y_m) / dt_s;
    m.yaw_rate_rad_per_s = wrap_angle_rad(pose.yaw_rad - last_vlp_fix_->pose.yaw_rad) / dt_s;
  }
  return m;
}

Pose2 RobotLocalizer::frame_to(TimeNs frame_t_ns, TimeNs t_ns, double yaw_rate_rad_per_s) const {
  if (auto rel = odometry_.relative_motion(frame_t_ns, t_ns)) return *rel;
  // No odometry around the frame: only the turn is known, from the yaw rate.
  return Pose2{0.0, 0.0, 0.0, wrap_angle_rad(yaw_rate_rad_per_s * ns_to_s(t_ns - frame_t_ns))};
}

std::variant<Fix, NoFix> RobotLocalizer::solve_vlp(const Pending& p) {
  const LedMap* map = map_.get();
  if (map == nullptr) return NoFix{NoFixReason::kNoMap, "no LED map set for this robot"};
  const FrameObservation& frame = p.frame;
  const std::vector<std::size_t> lights = usable_lights(frame, map, config_.min_confidence);
  if (lights.empty()) return explain_no_light(frame, map);

  const std::optional<YawMatch> match = p.sync ? p.sync->match : std::nullopt;
  const TimeNs ref_exposure = frame.lights[lights.front()].exposure_t_ns;
  const double rate = match ? match->yaw_rate_rad_per_s : 0.0;
  const std::optional<double> bias = yaw_bias_rad();
  // The mount as self-calibration has it so far, and disc sizes rescaled.
  const MountCorrection correction = mount_calibration_.correction();
  const Mount mount = corrected_mount(config_.mount, correction);
  const double diameter_scale = 1.0 + correction.diameter_scale;

  std::vector<LedObservation> observations;
  observations.reserve(lights.size());
  for (std::size_t i : lights) {
    const DecodedLight& l = frame.lights[i];
    LedObservation o;
    o.led = *map->find(*l.detection.led_id);
    o.u_px = l.detection.u_px;
    o.v_px = l.detection.v_px;
    o.diameter_px = l.detection.diameter_px / diameter_scale;
    o.centre_sigma_px = l.detection.centre_sigma_px;
    o.diameter_sigma_px = l.detection.diameter_sigma_px / diameter_scale;
    o.t_offset_ns = l.exposure_t_ns - frame.t_ns;
    o.frame_to_observation = frame_to(frame.t_ns, l.exposure_t_ns, rate);
    observations.push_back(o);
  }

  // The yaw sensor at the reference light's exposure, bias-corrected.
  std::optional<YawMeasurement> yaw_at_ref;
  if (match) yaw_at_ref = YawMeasurement{wrap_angle_rad(match->yaw_rad - bias.value_or(0.0)), match->yaw_sigma_rad};

  // `used`: how many of the observations (from the first) the fix used;
  // `yaw_at_frame`: the yaw measurement it was solved with, at the frame's t_ns.
  auto make_fix = [&](const PoseFix& solved, std::size_t used, std::optional<YawMeasurement> yaw_at_frame) {
    FixEvidence evidence;
    evidence.observations.assign(observations.begin(), observations.begin() + static_cast<std::ptrdiff_t>(used));
    for (LedObservation& o : evidence.observations) {
      o.diameter_px *= diameter_scale;  // as measured
      o.diameter_sigma_px *= diameter_scale;
    }
    evidence.pose = solved.pose;
    evidence.yaw = yaw_at_frame;
    evidence.floor = config_.floor;
    evidence.use_diameter = config_.use_diameter;
    const Motion motion = motion_at(frame.t_ns, solved.pose);
    evidence.speed_mps = motion.speed_mps;
    evidence.yaw_rate_rad_per_s = motion.yaw_rate_rad_per_s;
    mount_calibration_.add(evidence, config_.camera, config_.mount);
    Fix fix;
    fix.pose = solved.pose;
    fix.covariance = solved.covariance;
    fix.source = FixSource::kVlp;
    fix.led_ids = solved.led_ids;
    fix.sync_gap_ns = match ? match->gap_ns : 0;
    fix.yaw_estimated = solved.yaw_estimated;
    PoseEstimate anchor;
    anchor.t_ns = frame.t_ns;
    anchor.pose = solved.pose;
    anchor.covariance = solved.covariance;
    last_vlp_fix_ = anchor;
    // Without odometry at the frame's time there is nothing to carry it with.
    (void)odometry_.set_fix(anchor);
    return fix;
  };

  std::string multi_error;
  if (observations.size() >= 2) {
    std::optional<YawMeasurement> prior;
    if (yaw_at_ref) {
      // The prior holds at the frame's t_ns: undo the turn from t_ns to the exposure.
      const Pose2 to_ref = frame_to(frame.t_ns, ref_exposure, rate);
      prior = YawMeasurement{wrap_angle_rad(yaw_at_ref->yaw_rad - to_ref.yaw_rad), yaw_at_ref->sigma_rad};
    }
    MultiLedOptions options;
    options.floor = config_.floor;
    options.use_diameters = config_.use_diameter;
    auto solved = solve_multi_led(observations, prior, config_.camera, mount, options);
    if (solved) {
      if (match && solved->yaw_estimated) {
        const Pose2 to_ref = frame_to(frame.t_ns, ref_exposure, rate);
        update_yaw_bias(wrap_angle_rad(match->yaw_rad - to_ref.yaw_rad), *solved);
      }
      return make_fix(*solved, observations.size(), prior);
    }
    multi_error = solved.error().message;
  }

  if (!yaw_at_ref) {
    const std::string why = p.sync ? p.sync->message : std::string("no yaw was requested");
    return NoFix{NoFixReason::kNoYaw,
                 "one LED in view needs a yaw, and none was matched: " + why +
                     (multi_error.empty() ? "" : "; multi-LED solve failed: " + multi_error)};
  }
  // One LED (or the multi-LED solve failed): the reference light with the yaw
  // matched at its own exposure instant.
  SingleLedOptions options;
  options.floor = config_.floor;
  options.use_diameter = config_.use_diameter;
  auto solved = solve_single_led(observations.front(), *yaw_at_ref, config_.camera, mount, options);
  if (!solved) {
    return NoFix{NoFixReason::kSolverFailed,
                 solved.error().message + (multi_error.empty() ? "" : "; multi-LED solve failed: " + multi_error)};
  }
  const Pose2 to_ref = observations.front().frame_to_observation;
  return make_fix(*solved, 1, YawMeasurement{wrap_angle_rad(yaw_at_ref->yaw_rad - to_ref.yaw_rad), yaw_at_ref->sigma_rad});
}

std::variant<Fix, NoFix> RobotLocalizer::carry_forward(const Pending& p, NoFix why) {
  const TimeNs t = p.frame.t_ns;
  if (!odometry_.has_fix()) return why;
  auto predicted = odometry_.predict(t);
  if (!predicted) {
    why.message += "; no odometry to carry the last fix: " + predicted.error().message;
    return why;
  }
  Fix fix;
  fix.pose = predicted->pose;
  fix.covariance = predicted->covariance;
  fix.source = FixSource::kOdom;
  fix.vlp_miss = std::move(why);
  return fix;
}

void RobotLocalizer::update_yaw_bias(double sensor_yaw_rad, const PoseFix& fix) {
  const YawBiasConfig& c = config_.yaw_bias;
  if (!c.enabled || fix.yaw_sigma_rad() > c.max_fix_yaw_sigma_rad) return;
  const double sample = wrap_angle_rad(sensor_yaw_rad - fix.pose.yaw_rad);
  if (std::abs(sample) > c.max_bias_rad) return;
  // Average the first fixes equally, then track slowly (bias drifts).
  ++yaw_bias_fixes_;
  const double weight = std::max(c.gain, 1.0 / yaw_bias_fixes_);
  yaw_bias_rad_ = wrap_angle_rad(yaw_bias_rad_ + weight * wrap_angle_rad(sample - yaw_bias_rad_));
}

std::optional<double> RobotLocalizer::yaw_bias_rad() const {
  if (!config_.yaw_bias.enabled || yaw_bias_fixes_ < config_.yaw_bias.min_fixes) return std::nullopt;
  return yaw_bias_rad_;
}

}  // namespace vlp
