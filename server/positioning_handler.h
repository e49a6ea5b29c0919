#pragma once
// A positioning session's business (session_handler.h): the robot's frames,
// yaw and odometry checked (sensor_checks.h) and handed to its
// RobotPipeline on the worker pool, whose answers go back through the
// session. The pipeline may outlive the session: started from the robot's
// previous connection if it may continue (robot_continuity.h), parked at
// the close for its next one, or taken over by it while this one still
// looks alive (the session is then told through `taken_over`).
//
// Thread safety: as SessionHandler.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "server/handshake.h"
#include "server/authenticator.h"
#include "server/robot_continuity.h"
#include "server/robot_pipeline.h"
#include "server/robot_stream.h"
#include "server/server_context.h"
#include "server/session_handler.h"
#include "server/wire_answers.h"

namespace vlp::server {

class PositioningHandler final : public SessionHandler {
 public:
  // How the session's answers are made (they reach it through a weak
  // reference: a pipeline must not keep its session alive).
  using MakeSink = std::function<std::shared_ptr<AnswerSink>(AnswerTaps)>;

  struct Start {
    std::uint64_t session_id = 0;
    std::int64_t connected_unix_ns = 0;
    const AcceptedHello* accepted = nullptr;
    const Principal* principal = nullptr;
    std::shared_ptr<BuildingMapSlot> slot;
    std::optional<RobotLearning> learning;  // what the store kept for the robot
    MakeSink make_sink;
    // From any thread: the robot's new connection took the pipeline over.
    std::function<void()> taken_over;
  };
  // The robot's pipeline, continued or new; a Refusal (INVALID_CAMERA) for
  // the HelloReply if it cannot be made.
  static std::variant<std::unique_ptr<PositioningHandler>, Refusal> start(ServerContext& context, SessionLink& link,
                                                                          Start start);

  boost::asio::awaitable<void> on_message(ClientMessage& message, Clock::time_point received) override;
  bool finish(std::function<void()> done) override;
  std::uint64_t unanswered_frames() const override { return pipeline_->unanswered_frames(); }
  void on_closed(PipelineHold hold) override;
  bool describe(v1::SessionInfo& out) const override;

 private:
  PositioningHandler(ServerContext& context, SessionLink& link, const AcceptedHello& accepted,
                     std::shared_ptr<RobotPipeline> pipeline, RobotPipeline::Generation generation, RobotKey key,
                     std::shared_ptr<RobotTrack> track, std::uint64_t session_id);

  // Checks a robot's message and hands it to the pipeline, or refuses it.
  void submit(ClientMessage& message, Clock::time_point received);
  // Until the pipeline has used up a sample backlog (robot_pipeline.h).
  boost::asio::awaitable<void> wait_for_sample_backlog();

  ServerContext& context_;
  SessionLink& link_;
  RobotStream stream_;
  const std::shared_ptr<RobotPipeline> pipeline_;
  // The generation this session submits inputs with: a continued pipeline
  // ignores the late inputs of the connection it continues.
  const RobotPipeline::Generation generation_;
  const RobotKey key_;
  const std::shared_ptr<RobotTrack> track_;  // this session's entry on the robot board
  const std::uint64_t session_id_;
};

}  // namespace vlp::server
