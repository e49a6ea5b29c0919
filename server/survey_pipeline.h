#pragma once
// A survey session's work on the admin pool (server_context.h: never on a
// positioning worker): each Frame is decoded there
// (PNG + decode_frame without a map, exactly as `vlp-admin calibrate` does
// for stored crops) and added to the building's survey; each SlamPose joins
// the survey's SLAM track. Both run on one strand of the pool per session,
// so the I/O thread only submits and a survey finishing on another thread
// never blocks it.
//
// Every Frame is answered once it is in the survey, with a NoFix of reason
// SURVEY (NoFixAnswer without a reason) that says how many lights it held: the robot gets no positions
// from a survey session, but can pace its frames by the answers (as
// `vlp-admin replay --survey` does) so none is dropped. Frames in flight
// are bounded like a positioning session's (max_frames_in_flight; the
// oldest is dropped, counted and reported as FRAME_DROPPED), SLAM poses by
// kMaxQueuedSlamPoses. Input the survey cannot keep for its memory cap or
// the budget of all surveys is refused as SURVEY_FULL (survey_budget.h).
//
// Thread safety: submit_*, finish and the counters are safe from any
// thread; everything else runs on the strand.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>

#include "core/camera_model.h"
#include "core/frame_decoder.h"
#include "server/frames_in_flight.h"
#include "server/metrics.h"
#include "server/pipeline_answers.h"
#include "server/robot_inputs.h"
#include "server/server_config.h"
#include "server/survey_state.h"

namespace vlp::server {

// SLAM poses posted to the strand and not yet added; beyond it a pose is
// refused (INVALID_VALUE, not fatal): the pipeline is far behind.
inline constexpr std::uint32_t kMaxQueuedSlamPoses = 1024;

class SurveyPipeline : public std::enable_shared_from_this<SurveyPipeline> {
 public:
  using Clock = std::chrono::steady_clock;
  using Executor = boost::asio::thread_pool::executor_type;

  struct Settings {
    CameraModel camera;
    FrameDecoderConfig decoder;
    SessionLimits limits;
    std::uint64_t session_id = 0;
    std::string robot_id;  // for logs
  };

  static std::shared_ptr<SurveyPipeline> create(Executor executor, Settings settings,
                                                std::shared_ptr<SurveyState> survey, std::shared_ptr<AnswerSink> answers,
                                                Metrics& metrics);

  // The frame has passed SensorStreamChecks, the pose check_slam_pose.
  void submit_frame(EncodedFrame frame, Clock::time_point received);
  void submit_slam_pose(const SlamSample& pose);

  // Stops taking input, adds every queued frame, then calls done on the pool.
  void finish(std::function<void()> done);
  // The session ended: the robot may carry on from a new one.
  void detach();

  const std::shared_ptr<SurveyState>& survey() const { return survey_; }
  std::uint64_t frames_added() const { return added_.load(std::memory_order_relaxed); }
  std::uint64_t frames_dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t unanswered_frames() const { return unanswered_.load(std::memory_order_relaxed); }

 private:
  SurveyPipeline(Executor executor, Settings settings, std::shared_ptr<SurveyState> survey,
                 std::shared_ptr<AnswerSink> answers, Metrics& metrics);

  void drain();                      // strand
  void process(const QueuedFrame& queued);  // strand
  void refuse(const InputRefusal& refusal);

  boost::asio::strand<Executor> strand_;
  Settings settings_;
  std::shared_ptr<SurveyState> survey_;
  std::shared_ptr<AnswerSink> answers_;
  Metrics& metrics_;

  FramesInFlight frames_;

  std::atomic<std::uint32_t> queued_poses_{0};
  std::atomic<std::uint64_t> unanswered_{0};
  std::atomic<std::uint64_t> added_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace vlp::server
