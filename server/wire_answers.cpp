#include "server/wire_answers.h"

#include "proto/conversions.h"
#include "proto/result_codes.h"
#include "server/wire_replies.h"

namespace vlp::server {
namespace {

v1::NoFixReason to_wire(NoFixReason reason) {
  switch (reason) {
    case NoFixReason::kNoLed: return v1::NO_FIX_REASON_NO_LIGHT;
    case NoFixReason::kUnknownLed: return v1::NO_FIX_REASON_UNKNOWN_LED;
    case NoFixReason::kAmbiguous: return v1::NO_FIX_REASON_AMBIGUOUS_LED;
    case NoFixReason::kCutOff: return v1::NO_FIX_REASON_LED_CUT_OFF;
    case NoFixReason::kNoYaw: return v1::NO_FIX_REASON_NO_YAW;
    case NoFixReason::kSolverFailed: return v1::NO_FIX_REASON_SOLVER_FAILED;
    case NoFixReason::kNoMap: return v1::NO_FIX_REASON_NO_MAP;
  }
  return v1::NO_FIX_REASON_UNSPECIFIED;
}

v1::ResultCode to_wire(const InputRefusal& refusal) {
  if (refusal.kind == InputRefusal::Kind::kFrameDropped) return v1::RESULT_CODE_FRAME_DROPPED;
  if (refusal.kind == InputRefusal::Kind::kSurveyFull) return v1::RESULT_CODE_SURVEY_FULL;
  return proto::to_result_code(refusal.error.code, proto::ResultContext::kSensorData);
}

}  // namespace

InputRefusal frame_dropped(std::uint64_t frame_id, std::size_t max_frames, const std::string& advice) {
  return InputRefusal{InputRefusal::Kind::kFrameDropped,
                      make_error(ErrorCode::kLimitExceeded,
                                 "frame " + std::to_string(frame_id) + " dropped: more than " +
                                     std::to_string(max_frames) + " frames were waiting" +
                                     (advice.empty() ? "" : "; " + advice)),
                      frame_id};
}

void WireAnswers::send(std::vector<std::uint8_t> encoded) {
  if (auto sink = sink_.lock()) sink->deliver(std::move(encoded));
}

void WireAnswers::position(const PositionAnswer& answer) {
  const Fix& fix = answer.fix;
  v1::Position position;
  position.set_frame_id(answer.frame_id);
  proto::PositionPayload payload;
  payload.t_ns = answer.t_ns;
  payload.pose = fix.pose;
  payload.covariance = fix.covariance;
  payload.source = fix.source == FixSource::kVlp ? proto::PositionSource::kVlp : proto::PositionSource::kOdom;
  payload.led_ids = fix.led_ids;
  proto::ToProto(payload, &position);
  position.set_sync_gap_ns(fix.sync_gap_ns);
  position.set_map_version(answer.map_version);
  position.set_processing_ns(answer.processing_ns);
  metrics_.count_position(position.source());
  if (taps_.building) taps_.building->positions.fetch_add(1, std::memory_order_relaxed);
  const std::int64_t answered_unix_ns = server_time_ns();
  if (taps_.robot) taps_.robot->position(answer.t_ns, fix, answer.map_version, answered_unix_ns);
  send(encode_reply(proto::MessageType::kPosition, position));
  // After the robot's answer left: neither the feed nor MQTT delays it.
  if (taps_.feed || taps_.mqtt) {
    const LatestPosition latest{answer.t_ns, fix, answer.map_version, answered_unix_ns};
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    if (taps_.feed) taps_.feed->position(taps_.feed_robot, latest, now);
    if (taps_.mqtt) taps_.mqtt->position(taps_.feed_robot, latest, now);
  }
}

void WireAnswers::no_fix(const NoFixAnswer& answer) {
  v1::NoFix no_fix;
  no_fix.set_frame_id(answer.frame_id);
  no_fix.set_t_ns(answer.t_ns);
  no_fix.set_reason(answer.reason ? to_wire(*answer.reason) : v1::NO_FIX_REASON_SURVEY);
  no_fix.set_message(answer.message);
  metrics_.count_no_fix(no_fix.reason());
  if (taps_.building) taps_.building->no_fixes.fetch_add(1, std::memory_order_relaxed);
  if (taps_.robot) taps_.robot->no_fix();
  send(encode_reply(proto::MessageType::kNoFix, no_fix));
}

void WireAnswers::refuse(const InputRefusal& refusal) {
  const v1::ResultCode code = to_wire(refusal);
  metrics_.count_error(code);
  send(encode_error(code, refusal.error.message, refusal.frame_id, false));
}

}  // namespace vlp::server
