#pragma once
// One memory budget across every survey the server holds, and a cap per
// survey. A survey keeps every SLAM pose and every decoded light until it is
// finished (the solver needs them all), so without a bound a few surveys
// could grow until the process is killed for memory, taking positioning
// with it. Input is counted in the bytes the survey keeps for it
// (kSurveyPoseBytes, kSurveyFrameBytes, kSurveyLightBytes; vectors may hold
// up to twice that while they grow); input beyond either limit is refused
// (SURVEY_FULL on the wire) and the survey keeps what it has.
//
// Thread safety: every member is safe from any thread (one atomic).

#include <atomic>
#include <cstdint>

#include "calibration/pose_track.h"
#include "calibration/survey_types.h"
#include "core/expected.h"

namespace vlp::server {

inline constexpr std::uint64_t kSurveyPoseBytes = sizeof(calibration::TimedPose);
inline constexpr std::uint64_t kSurveyFrameBytes = 16;  // its seq and time, while it waits for the checkpoint
inline constexpr std::uint64_t kSurveyLightBytes = sizeof(calibration::SurveyDetection);

// The limits themselves are configuration (server_config.h:
// survey_memory_budget_bytes, survey_max_bytes).
class SurveyBudget {
 public:
  SurveyBudget(std::uint64_t total_bytes, std::uint64_t per_survey_bytes)
      : total_bytes_(total_bytes), per_survey_bytes_(per_survey_bytes) {}

  // Takes `bytes` more for a survey that holds `survey_bytes` already, or
  // refuses (kLimitExceeded, naming the limit and the numbers) and takes
  // nothing.
  Status reserve(std::uint64_t survey_bytes, std::uint64_t bytes);
  // Gives back what a survey held (it ended, or its input was not kept).
  void release(std::uint64_t bytes);

  std::uint64_t used_bytes() const { return used_.load(std::memory_order_relaxed); }
  std::uint64_t total_bytes() const { return total_bytes_; }
  std::uint64_t per_survey_bytes() const { return per_survey_bytes_; }

 private:
  const std::uint64_t total_bytes_;
  const std::uint64_t per_survey_bytes_;
  std::atomic<std::uint64_t> used_{0};
};

// What a frame with `lights` lights, or a pose, costs.
inline std::uint64_t survey_frame_bytes(std::size_t lights) { return kSurveyFrameBytes + lights * kSurveyLightBytes; }

}  // namespace vlp::server
