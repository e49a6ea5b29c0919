#include "server/positioning_handler.h"

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/this_coro.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <spdlog/spdlog.h>

#include "server/survey_checks.h"
#include "server/wire_inputs.h"
#include "server/wire_replies.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;

RobotPipeline::Settings pipeline_settings(ServerContext& context, const AcceptedHello& accepted,
                                          std::optional<RobotLearning> learning) {
  RobotPipeline::Settings settings;
  settings.localizer.camera = accepted.camera;
  settings.localizer.mount = accepted.mount;
  settings.localizer.sync.policy = accepted.sync_policy;
  settings.localizer.floor = accepted.floor;
  settings.limits = context.config.limits;
  settings.robot_id = accepted.robot_id;
  settings.localizer.hint.radius_m = context.config.hint_radius_mm * 1e-3;
  settings.localizer.hint.max_age_ns = TimeNs{context.config.hint_max_age_ms} * 1'000'000;
  settings.learning = std::move(learning);
  // Offered to the server's saver, which writes every robot's in one
  // transaction a second (server.cpp learning_flush_loop).
  if (accepted.store_learning) {
    settings.save_learning = [context = &context, building = accepted.building,
                              robot = accepted.robot_id](const RobotLearning& learnt) {
      context->learnings.offer(building, robot, learnt);
    };
  }
  return settings;
}

}  // namespace

std::variant<std::unique_ptr<PositioningHandler>, Refusal> PositioningHandler::start(ServerContext& context,
                                                                                     SessionLink& link, Start start) {
  const AcceptedHello& accepted = *start.accepted;
  RobotPipeline::Settings settings = pipeline_settings(context, accepted, std::move(start.learning));
  // The answers are also noted for the HTTP API (robot_board.h) and the
  // per-building metrics on their way out.
  std::shared_ptr<RobotTrack> track =
      context.robots.open(accepted.building, accepted.robot_id, start.session_id, start.connected_unix_ns);
  // ... and the live feed's subscribers see it join, then its positions.
  const FeedRobot feed_robot{accepted.building, accepted.robot_id, start.session_id};
  context.feed.session_joined(feed_robot, start.connected_unix_ns);
  const auto sink = [&] {
    return start.make_sink(AnswerTaps{track, context.building_counts.of(accepted.building), &context.feed, feed_robot,
                                      context.mqtt.get()});
  };
  // The same robot's earlier connection, parked or still looking alive
  // (robot_continuity.h): continued if it may be, else finished.
  // Keyed by the credential too: a robot id presented with another
  // credential is not this robot, and may neither continue nor supersede it.
  RobotKey key{accepted.building, accepted.robot_id, start.principal->key_id, accepted.resume_token};
  // A session that stores what it learns is the robot itself: another
  // instance's parked pipelines of its id are from before it restarted.
  RobotContinuity::Taken taken = context.continuity.take(key, /*supersede_others=*/accepted.store_learning);
  // What an earlier pipeline learnt is newer than the store's (written
  // once a second): the new one starts from it.
  for (const std::shared_ptr<RobotPipeline>& old : taken.superseded) {
    if (accepted.load_learning && !taken.same) settings.learning = old->learning();
    old->finish([] {});
  }
  std::shared_ptr<RobotPipeline> pipeline = std::move(taken.same);
  RobotPipeline::Generation generation = 0;
  if (pipeline && accepted.may_continue && pipeline->continues(settings)) {
    generation = pipeline->attach(sink());
    context.metrics.robot_sessions_continued.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("{} robot {} continues the positioning of its previous connection ({} frames unanswered there)",
                 link.tag(), accepted.robot_id, pipeline->unanswered_frames());
  } else {
    if (pipeline) {
      if (accepted.load_learning) settings.learning = pipeline->learning();
      spdlog::info("{} robot {}: its previous connection's positioning is not continued ({})", link.tag(),
                   accepted.robot_id, accepted.may_continue ? "camera, mount, sync, floor or learning differ"
                                                            : "Hello.learning FRESH");
      pipeline->finish([] {});
    }
    Expected<std::shared_ptr<RobotPipeline>> created = RobotPipeline::create(
        context.workers.get_executor(), std::move(settings), start.slot, sink(), context.metrics);
    if (!created) {
      context.robots.close(track);
      context.feed.session_left(feed_robot, server_time_ns());
      if (context.mqtt) context.mqtt->session_left(start.session_id);
      return Refusal{v1::RESULT_CODE_INVALID_CAMERA, "Hello: " + created.error().message, 0, true};
    }
    pipeline = std::move(*created);
    generation = pipeline->generation();
  }
  context.continuity.live(key, start.session_id, pipeline, std::move(start.taken_over));
  return std::unique_ptr<PositioningHandler>(new PositioningHandler(
      context, link, accepted, std::move(pipeline), generation, std::move(key), std::move(track), start.session_id));
}

PositioningHandler::PositioningHandler(ServerContext& context, SessionLink& link, const AcceptedHello& accepted,
                                       std::shared_ptr<RobotPipeline> pipeline, RobotPipeline::Generation generation,
                                       RobotKey key, std::shared_ptr<RobotTrack> track, std::uint64_t session_id)
    : context_(context),
      link_(link),
      stream_(accepted.camera, context.config.limits, context.metrics),
      pipeline_(std::move(pipeline)),
      generation_(generation),
      key_(std::move(key)),
      track_(std::move(track)),
      session_id_(session_id) {}

asio::awaitable<void> PositioningHandler::on_message(ClientMessage& message, Clock::time_point received) {
  submit(message, received);
  co_await wait_for_sample_backlog();
}

void PositioningHandler::submit(ClientMessage& message, Clock::time_point received) {
  if (auto* frame = std::get_if<v1::Frame>(&message)) {
    if (stream_.accept_frame(*frame, link_)) pipeline_->submit_frame(from_wire(std::move(*frame)), received, generation_);
  } else if (auto* yaw = std::get_if<v1::Yaw>(&message)) {
    if (std::optional<Refusal> refusal = stream_.checks().check_yaw(*yaw)) {
      link_.send_refusal(*refusal);
      return;
    }
    context_.metrics.yaw_samples.fetch_add(1, std::memory_order_relaxed);
    pipeline_->submit_yaw(from_wire(*yaw), received, generation_);
  } else if (auto* odometry = std::get_if<v1::Odometry>(&message)) {
    if (std::optional<Refusal> refusal = stream_.checks().check_odometry(*odometry)) {
      link_.send_refusal(*refusal);
      return;
    }
    context_.metrics.odometry_samples.fetch_add(1, std::memory_order_relaxed);
    pipeline_->submit_odometry(from_wire(*odometry), received, generation_);
  } else if (std::holds_alternative<v1::SlamPose>(message)) {
    link_.send_refusal(slam_pose_outside_survey());
  }
}

asio::awaitable<void> PositioningHandler::wait_for_sample_backlog() {
  // A robot whose samples arrive faster than its pipeline uses them (a
  // burst after a stall, a replay at full speed) is not read from until
  // the pipeline catches up: TCP holds the rest on the robot's side, and
  // no sample an answer depends on is dropped. Only this session waits.
  if (pipeline_->queued_samples() < kPauseReadingAtQueuedSamples) co_return;
  context_.metrics.sample_backlog_pauses.fetch_add(1, std::memory_order_relaxed);
  asio::steady_timer timer(co_await asio::this_coro::executor);
  while (!link_.closed() && pipeline_->queued_samples() >= kResumeReadingAtQueuedSamples) {
    timer.expires_after(kSampleBacklogPoll);
    co_await timer.async_wait(asio::as_tuple(asio::use_awaitable));
    link_.not_idle();
  }
}

bool PositioningHandler::finish(std::function<void()> done) {
  // Finished here, not parked: the robot's next connection finds nothing to continue.
  context_.continuity.forget(key_, session_id_);
  pipeline_->finish(std::move(done));
  return true;
}

void PositioningHandler::on_closed(PipelineHold hold) {
  context_.robots.close(track_);  // its latest position stays readable
  const RobotSnapshot left = track_->snapshot();
  context_.feed.session_left(FeedRobot{left.building, left.robot_id, left.session_id}, server_time_ns());
  if (context_.mqtt) context_.mqtt->session_left(left.session_id);
  if (hold != PipelineHold::kOwned) return;  // taken over, or finished by a shutdown
  if (!key_.resume_token.empty()) {
    // Parked under the registry's lock, so that a new connection of the
    // robot either finds it parked or has already taken it (then it is not
    // touched here: it answers that connection now).
    context_.continuity.park(key_, session_id_, Clock::now());
    return;
  }
  pipeline_->finish([] {});  // no way back for this robot: answers nobody, offers what it learnt
}

bool PositioningHandler::describe(v1::SessionInfo& out) const {
  out.set_frames_received(stream_.frames_received());
  out.set_positions_sent(pipeline_->positions_sent());
  out.set_frames_dropped(pipeline_->frames_dropped());
  out.set_map_version(pipeline_->map_version());
  const RobotPipeline::Calibration c = pipeline_->calibration();
  out.set_mount_roll_rad(c.mount.roll_rad);
  out.set_mount_pitch_rad(c.mount.pitch_rad);
  out.set_disc_scale(c.mount.diameter_scale);
  out.set_calibration_fixes(static_cast<std::uint64_t>(c.mount.fixes_used));
  if (c.yaw_bias_rad) out.set_yaw_bias_rad(*c.yaw_bias_rad);
  return true;
}

}  // namespace vlp::server
