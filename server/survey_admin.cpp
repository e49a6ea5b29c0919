#include "server/survey_admin.h"

#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include <spdlog/spdlog.h>

#include "calibration/survey_map_file.h"
#include "calibration/survey_report.h"
#include "proto/conversions.h"
#include "proto/result_codes.h"
#include "server/admin_handler.h"

namespace vlp::server {
namespace {

void refuse(v1::AdminReply& reply, v1::ResultCode code, std::string message) {
  reply.set_result(code);
  reply.set_message(std::move(message));
}

// The building's survey, or nullptr with the refusal already in `reply`.
std::shared_ptr<SurveyState> find_survey(const std::string& building, const char* request, ServerContext& context,
                                         v1::AdminReply& reply) {
  if (building.empty() || building.size() > proto::kMaxBuildingNameBytes) {
    refuse(reply, v1::RESULT_CODE_INVALID_VALUE,
           std::string(request) + ".building must be 1.." + std::to_string(proto::kMaxBuildingNameBytes) + " bytes");
    return nullptr;
  }
  std::shared_ptr<SurveyState> survey = context.surveys.find(building);
  if (!survey) {
    refuse(reply, v1::RESULT_CODE_INVALID_VALUE,
           "no survey of building '" + building +
               "' is running on this server; a robot starts one with a survey session (Hello.mode SURVEY)");
  }
  return survey;
}

// A surveyor credential ends only its own survey: the robot it drives may be
// another team's in the same building. Admin roles end any (their building
// scope was checked before).
bool may_end(const Principal& who, const SurveyState& survey, const char* request, v1::AdminReply& reply) {
  if (who.kind != Principal::Kind::kCredential || who.grant.role != auth::Role::kSurveyor) return true;
  if (survey.owner().owned_by_credential(who.key_id)) return true;
  refuse(reply, v1::RESULT_CODE_PERMISSION_DENIED,
         std::string(request) + ": credential '" + who.name + "' did not start the survey of '" + survey.building() +
             "' (robot '" + survey.robot_id() +
             "' feeds it with another credential); a surveyor ends only its own survey, a server-admin any");
  return false;
}

// SurveyFinish's placement and count as the solver's options (the same
// choice `vlp-admin calibrate` offers); the ranges are the solver's own.
Expected<calibration::SurveyOptions> finish_options(const v1::SurveyFinish& request) {
  const bool diameter = request.led_diameter_m() != 0.0;
  const bool height = request.ceiling_height_m() != 0.0;
  if (diameter == height) {
    return make_error(ErrorCode::kInvalidArgument,
                      "SurveyFinish needs exactly one of led_diameter_m and ceiling_height_m (got " +
                          std::to_string(request.led_diameter_m()) + " and " +
                          std::to_string(request.ceiling_height_m()) + ")");
  }
  calibration::SurveyOptions options;
  options.building = request.building();
  if (diameter) options.led_diameter_m = request.led_diameter_m();
  if (height) options.ceiling_height_m = request.ceiling_height_m();
  if (request.led_count() > kMaxLedsPerMap) {
    return make_error(ErrorCode::kInvalidArgument, "SurveyFinish.led_count " + std::to_string(request.led_count()) +
                                                       " is more than " + std::to_string(kMaxLedsPerMap));
  }
  if (request.led_count() > 0) options.led_count = request.led_count();
  if (Status s = calibration::validate(options); !s) return make_error(s.error().code, "SurveyFinish: " + s.error().message);
  return options;
}

void fill_survey_status(const SurveyState& survey, const ServerContext& context, v1::SurveyStatus* out) {
  const SurveyProgress p = survey.progress();
  out->set_building(survey.building());
  out->set_frames(p.status.frames);
  out->set_detections(p.status.detections);
  out->set_leds_found(static_cast<std::uint32_t>(p.status.frequencies_hz.size()));
  for (std::size_t i = 0; i < p.status.frequencies_hz.size(); ++i) {
    v1::Led* led = out->add_leds();
    led->set_id(static_cast<std::uint32_t>(i + 1));
    led->set_frequency_hz(p.status.frequencies_hz[i]);
  }
  out->set_distance_driven_m(p.distance_driven_m);
  out->set_slam_poses(p.status.poses);
  out->set_modulated(p.status.modulated);
  out->set_modulated_with_pose(p.status.modulated_with_pose);
  out->set_first_frame_t_ns(p.status.first_frame_t_ns);
  out->set_last_frame_t_ns(p.status.last_frame_t_ns);
  out->set_first_pose_t_ns(p.status.first_pose_t_ns);
  out->set_last_pose_t_ns(p.status.last_pose_t_ns);
  out->set_robot_id(p.robot_id);
  out->set_robot_connected(p.robot_connected);
  out->set_memory_bytes(p.held_bytes);
  out->set_memory_cap_bytes(context.survey_budget.per_survey_bytes());
  out->set_last_input_unix_ns(p.last_input_unix_ns);
  out->set_resumed(p.restored);
  out->set_idle_timeout_s(context.config.survey_idle_timeout_s);
}

// The survey has ended: its checkpoint goes now, not at the next flush, so
// that a restart right after the reply does not bring it back.
void drop_checkpoint(ServerContext& context, const std::string& building) {
  Expected<SurveyFlushStats> flushed = context.survey_checkpoints.flush();
  if (!flushed) {
    spdlog::warn("admin: the checkpoint of the survey of '{}' is dropped at a later flush: {}", building,
                 flushed.error().message);
  }
}

}  // namespace

void answer_survey_status(const v1::SurveyStatusGet& request, ServerContext& context, v1::AdminReply& reply) {
  std::shared_ptr<SurveyState> survey = find_survey(request.building(), "SurveyStatusGet", context, reply);
  if (!survey) return;
  fill_survey_status(*survey, context, reply.mutable_survey_status());
  reply.set_result(v1::RESULT_CODE_OK);
}

void answer_survey_discard(const v1::SurveyDiscard& request, const Principal& who, ServerContext& context,
                           v1::AdminReply& reply) {
  std::shared_ptr<SurveyState> survey = find_survey(request.building(), "SurveyDiscard", context, reply);
  if (!survey || !may_end(who, *survey, "SurveyDiscard", reply)) return;
  // The status is read before the end detaches the robot, so the reply
  // says whether it was still connected.
  fill_survey_status(*survey, context, reply.mutable_survey_status());
  context.surveys.end(survey, SurveyState::Ending::kDiscarded);
  drop_checkpoint(context, survey->building());
  const v1::SurveyStatus& s = reply.survey_status();
  spdlog::info("admin: survey of '{}' (robot '{}') discarded with {} frames and {} SLAM poses", survey->building(),
               survey->robot_id(), s.frames(), s.slam_poses());
  reply.set_result(v1::RESULT_CODE_OK);
}

void answer_survey_finish(const v1::SurveyFinish& request, const Principal& who, ServerContext& context,
                          v1::AdminReply& reply) {
  std::shared_ptr<SurveyState> survey = find_survey(request.building(), "SurveyFinish", context, reply);
  if (!survey || !may_end(who, *survey, "SurveyFinish", reply)) return;
  Expected<calibration::SurveyOptions> options = finish_options(request);
  if (!options) return refuse(reply, v1::RESULT_CODE_INVALID_VALUE, options.error().message);
  Expected<calibration::SurveyResult> result = survey->finish(*options, context.hooks.before_survey_solve);
  if (!result) {
    return refuse(reply, proto::to_result_code(result.error().code),
                  "survey of '" + request.building() + "': " + result.error().message);
  }
  v1::SurveyFinished* out = reply.mutable_survey_finished();
  std::ostringstream report;
  calibration::print_survey_report(report, *result);
  out->set_report(report.str());
  out->set_map_file_json(calibration::survey_map_json(*result));
  for (const std::string& w : result->warnings) out->add_warnings(w);
  out->set_frames(result->counts.frames);
  out->set_detections(result->counts.detections);
  out->set_detections_used(result->counts.used);
  std::uint64_t version = 0;
  if (request.upload()) {
    Expected<MapVersionInfo> stored = store_and_publish(result->map, context);
    if (!stored) {
      reply.clear_survey_finished();
      return refuse(reply, proto::to_result_code(stored.error().code, proto::ResultContext::kMap),
                    "survey of '" + request.building() + "': the map was not stored: " + stored.error().message);
    }
    version = stored->version;
    fill_map_summary(*stored, out->mutable_stored());
    out->set_uploaded(true);
    // Uploaded: the survey is done. A robot that is still connected keeps
    // its session, but its further input is refused as superseded.
    context.surveys.end(survey, SurveyState::Ending::kUploaded);
    drop_checkpoint(context, request.building());
    spdlog::info("admin: survey of '{}' finished and uploaded as version {} ({} LEDs)", request.building(), version,
                 result->map.leds.size());
  }
  *out->mutable_map() = proto::ToProto(result->map, version);
  reply.set_result(v1::RESULT_CODE_OK);
}

}  // namespace vlp::server
