#pragma once
// A survey session's business (session_handler.h): frames and SLAM poses
// into the building's survey through a SurveyPipeline on the admin pool.
// Yaw and odometry pass the same checks as in positioning (a robot's
// streams stay well-formed whatever the mode) but are not used: the SLAM
// pose has the yaw. The survey outlives the session (survey_registry.h):
// the robot may carry on from a new connection.
//
// Thread safety: as SessionHandler.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <variant>

#include "server/authenticator.h"
#include "server/handshake.h"
#include "server/robot_stream.h"
#include "server/server_context.h"
#include "server/session_handler.h"
#include "server/survey_pipeline.h"

namespace vlp::server {

class SurveyHandler final : public SessionHandler {
 public:
  // Joins the building's survey as `principal` (`presented`: the Hello's
  // credentials); a Refusal for the HelloReply if it may not.
  static std::variant<std::unique_ptr<SurveyHandler>, Refusal> start(ServerContext& context, SessionLink& link,
                                                                     const AcceptedHello& accepted,
                                                                     const Principal& principal,
                                                                     std::string_view presented,
                                                                     std::uint64_t session_id,
                                                                     std::shared_ptr<AnswerSink> answers);

  // The HelloReply's message: what the survey holds so far.
  std::string welcome() const { return pipeline_->survey()->welcome(); }

  boost::asio::awaitable<void> on_message(ClientMessage& message, Clock::time_point received) override;
  bool finish(std::function<void()> done) override;
  std::uint64_t unanswered_frames() const override { return pipeline_->unanswered_frames(); }
  void on_closed(PipelineHold hold) override;
  bool describe(v1::SessionInfo& out) const override;

 private:
  SurveyHandler(ServerContext& context, SessionLink& link, const AcceptedHello& accepted,
                std::shared_ptr<SurveyPipeline> pipeline);

  SessionLink& link_;
  RobotStream stream_;
  const std::shared_ptr<SurveyPipeline> pipeline_;
};

}  // namespace vlp::server
