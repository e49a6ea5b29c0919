#include "server/survey_handler.h"

#include "server/survey_checks.h"
#include "server/survey_owner.h"
#include "server/wire_inputs.h"

namespace vlp::server {

std::variant<std::unique_ptr<SurveyHandler>, Refusal> SurveyHandler::start(
    ServerContext& context, SessionLink& link, const AcceptedHello& accepted, const Principal& principal,
    std::string_view presented, std::uint64_t session_id, std::shared_ptr<AnswerSink> answers) {
  // The survey belongs to what this session authenticated as (survey_owner.h).
  SurveyOwner owner = principal.kind == Principal::Kind::kCredential
                          ? SurveyOwner::of_credential(accepted.robot_id, principal.key_id)
                          : SurveyOwner::of_shared_token(accepted.robot_id, presented);
  std::variant<std::shared_ptr<SurveyState>, Refusal> joined = context.surveys.join(
      SurveyJoin{accepted.building, std::move(owner), accepted.camera, accepted.mount, session_id});
  if (auto* refusal = std::get_if<Refusal>(&joined)) return std::move(*refusal);
  SurveyPipeline::Settings settings;
  settings.camera = accepted.camera;
  settings.limits = context.config.limits;
  settings.session_id = session_id;
  settings.robot_id = accepted.robot_id;
  // Survey work runs on the admin pool: a survey never takes a positioning worker.
  auto pipeline = SurveyPipeline::create(context.admin_workers.get_executor(), std::move(settings),
                                         std::move(std::get<std::shared_ptr<SurveyState>>(joined)),
                                         std::move(answers), context.metrics);
  return std::unique_ptr<SurveyHandler>(new SurveyHandler(context, link, accepted, std::move(pipeline)));
}

SurveyHandler::SurveyHandler(ServerContext& context, SessionLink& link, const AcceptedHello& accepted,
                             std::shared_ptr<SurveyPipeline> pipeline)
    : link_(link), stream_(accepted.camera, context.config.limits, context.metrics), pipeline_(std::move(pipeline)) {}

boost::asio::awaitable<void> SurveyHandler::on_message(ClientMessage& message, Clock::time_point received) {
  if (auto* frame = std::get_if<v1::Frame>(&message)) {
    if (stream_.accept_frame(*frame, link_)) pipeline_->submit_frame(from_wire(std::move(*frame)), received);
  } else if (auto* pose = std::get_if<v1::SlamPose>(&message)) {
    if (std::optional<Refusal> refusal = check_slam_pose(*pose)) {
      link_.send_refusal(*refusal);
    } else {
      pipeline_->submit_slam_pose(from_wire(*pose));
    }
  } else if (auto* yaw = std::get_if<v1::Yaw>(&message)) {
    if (std::optional<Refusal> refusal = stream_.checks().check_yaw(*yaw)) link_.send_refusal(*refusal);
  } else if (auto* odometry = std::get_if<v1::Odometry>(&message)) {
    if (std::optional<Refusal> refusal = stream_.checks().check_odometry(*odometry)) link_.send_refusal(*refusal);
  }
  co_return;
}

bool SurveyHandler::finish(std::function<void()> /*done*/) {
  // Told to add what it holds, but not waited for: so it has been since the
  // reconnect change (cfdc38b), whether or not that was meant.
  pipeline_->finish([] {});
  return false;
}

void SurveyHandler::on_closed(PipelineHold /*hold*/) {
  pipeline_->detach();  // the robot may carry on from a new connection
}

bool SurveyHandler::describe(v1::SessionInfo& out) const {
  out.set_frames_received(stream_.frames_received());
  out.set_frames_dropped(pipeline_->frames_dropped());  // a survey session sends no positions
  return true;
}

}  // namespace vlp::server
