#include "server/survey_pipeline.h"

#include <optional>
#include <variant>

#include <boost/asio/post.hpp>
#include <spdlog/spdlog.h>

#include "server/crop_decoding.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;

// The survey's own refusals of a limit (its cap, the budget of all surveys,
// the accumulator's counts) are SURVEY_FULL: the robot should stop sending,
// not fix the input.
InputRefusal::Kind kind_of_survey_error(const Error& error, InputRefusal::Kind otherwise) {
  return error.code == ErrorCode::kLimitExceeded ? InputRefusal::Kind::kSurveyFull : otherwise;
}

}  // namespace

std::shared_ptr<SurveyPipeline> SurveyPipeline::create(Executor executor, Settings settings,
                                                       std::shared_ptr<SurveyState> survey,
                                                       std::shared_ptr<AnswerSink> answers, Metrics& metrics) {
  return std::shared_ptr<SurveyPipeline>(
      new SurveyPipeline(executor, std::move(settings), std::move(survey), std::move(answers), metrics));
}

SurveyPipeline::SurveyPipeline(Executor executor, Settings settings, std::shared_ptr<SurveyState> survey,
                               std::shared_ptr<AnswerSink> answers, Metrics& metrics)
    : strand_(asio::make_strand(executor)),
      settings_(std::move(settings)),
      survey_(std::move(survey)),
      answers_(std::move(answers)),
      metrics_(metrics),
      frames_(settings_.limits.max_frames_in_flight) {}

void SurveyPipeline::refuse(const InputRefusal& refusal) { answers_->refuse(refusal); }

void SurveyPipeline::submit_frame(EncodedFrame frame, Clock::time_point received) {
  FramesInFlight::Pushed pushed = frames_.push(QueuedFrame{std::move(frame), received});
  if (!pushed.accepted) return;
  if (pushed.evicted) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    metrics_.frames_dropped.fetch_add(1, std::memory_order_relaxed);
    refuse(frame_dropped(pushed.evicted->frame.frame_id, frames_.capacity(),
                         "a survey loses it: pace frames by their answers"));
  } else {
    unanswered_.fetch_add(1, std::memory_order_relaxed);
  }
  if (pushed.schedule_drain) asio::post(strand_, [self = shared_from_this()] { self->drain(); });
}

void SurveyPipeline::submit_slam_pose(const SlamSample& pose) {
  if (queued_poses_.fetch_add(1, std::memory_order_relaxed) >= kMaxQueuedSlamPoses) {
    queued_poses_.fetch_sub(1, std::memory_order_relaxed);
    metrics_.sensor_samples_dropped.fetch_add(1, std::memory_order_relaxed);
    refuse(InputRefusal{InputRefusal::Kind::kSampleRefused,
                        make_error(ErrorCode::kInvalidArgument,
                                   "SlamPose at t_ns " + std::to_string(pose.t_ns) + " refused: more than " +
                                       std::to_string(kMaxQueuedSlamPoses) + " poses are waiting to be added"),
                        0});
    return;
  }
  const TimeNs t_ns = pose.t_ns;
  const Pose2 base_link_in_map = pose.base_link_in_map;
  asio::post(strand_, [self = shared_from_this(), t_ns, base_link_in_map] {
    self->queued_poses_.fetch_sub(1, std::memory_order_relaxed);
    if (Status s = self->survey_->add_slam_pose(self->settings_.session_id, t_ns, base_link_in_map); !s) {
      self->refuse(InputRefusal{kind_of_survey_error(s.error(), InputRefusal::Kind::kSampleRefused), s.error(), 0});
      return;
    }
    self->metrics_.slam_poses.fetch_add(1, std::memory_order_relaxed);
  });
}

void SurveyPipeline::drain() {
  while (std::optional<QueuedFrame> next = frames_.next_for_drain()) process(*next);
}

void SurveyPipeline::process(const QueuedFrame& queued) {
  const EncodedFrame& frame = queued.frame;
  unanswered_.fetch_sub(1, std::memory_order_relaxed);
  auto refused = [&](const Error& error, InputRefusal::Kind kind) {
    metrics_.frames_refused.fetch_add(1, std::memory_order_relaxed);
    refuse(InputRefusal{kind, Error{error.code, "survey frame " + std::to_string(frame.frame_id) + ": " + error.message},
                        frame.frame_id});
  };
  Expected<DecodedCrops> crops = decode_crops(frame, settings_.limits.max_crop_pixels);
  if (!crops) return refused(crops.error(), InputRefusal::Kind::kFrameRefused);
  // No map: a survey is what makes the map. Same decoder and settings as
  // the offline survey (calibration/recording_survey.cpp) for stored crops.
  Expected<FrameObservation> observation = decode_frame(crops->frame, settings_.camera, nullptr, settings_.decoder);
  if (!observation) return refused(observation.error(), InputRefusal::Kind::kFrameRefused);
  const Status added = survey_->add_frame(settings_.session_id, *observation);
  if (!added) return refused(added.error(), kind_of_survey_error(added.error(), InputRefusal::Kind::kFrameRefused));
  const std::size_t lights = observation->lights.size();
  added_.fetch_add(1, std::memory_order_relaxed);
  metrics_.survey_frames.fetch_add(1, std::memory_order_relaxed);
  metrics_.survey_detections.fetch_add(lights, std::memory_order_relaxed);
  metrics_.frames_answered.fetch_add(1, std::memory_order_relaxed);
  answers_->no_fix(NoFixAnswer{frame.frame_id, frame.t_ns, std::nullopt,
                               "added to the survey of '" + survey_->building() + "': " + std::to_string(lights) +
                                   (lights == 1 ? " light" : " lights")});
}

void SurveyPipeline::finish(std::function<void()> done) {
  frames_.stop();
  asio::post(strand_, [self = shared_from_this(), done = std::move(done)] {
    // Queued frames are added, not dropped: they are survey data.
    while (std::optional<QueuedFrame> next = self->frames_.pop()) self->process(*next);
    done();
  });
}

void SurveyPipeline::detach() {
  // After the frames and poses already posted, so they still count.
  asio::post(strand_, [self = shared_from_this()] { self->survey_->detach(self->settings_.session_id); });
}

}  // namespace vlp::server
