#pragma once
// What a pipeline tells its robot, as values, and the interface it tells it
// through. The session's edge (server/wire_answers.h) turns them into wire
// messages; tests can collect them as they are.
//
// Thread safety: an AnswerSink is called from the worker pool, possibly
// from several threads for one session (positioning and survey answers of
// different strands); implementations must be thread-safe.

#include <cstdint>
#include <optional>
#include <string>

#include "core/expected.h"
#include "core/robot_localizer.h"

namespace vlp::server {

// A frame solved (VLP) or carried forward (odometry).
struct PositionAnswer {
  std::uint64_t frame_id = 0;
  TimeNs t_ns = 0;  // the frame's
  Fix fix;
  std::uint64_t map_version = 0;
  std::int64_t processing_ns = 0;  // received to answered, on the server
};

// A frame with no position. `reason` unset: a survey frame, added to the
// survey (a survey session answers every frame this way).
struct NoFixAnswer {
  std::uint64_t frame_id = 0;
  TimeNs t_ns = 0;
  std::optional<NoFixReason> reason;
  std::string message;
};

// An input the pipeline could not use.
struct InputRefusal {
  enum class Kind {
    kFrameDropped,  // evicted unanswered: more frames were waiting than allowed
    kFrameRefused,  // its crops or lights were refused (error says why)
    kSampleRefused, // a sensor sample refused (error says why)
    kSurveyFull,    // not taken: the survey's cap or the budget of all surveys (survey_budget.h)
  };
  Kind kind = Kind::kFrameRefused;
  Error error;
  std::uint64_t frame_id = 0;  // 0 for samples
};

class AnswerSink {
 public:
  virtual ~AnswerSink() = default;
  virtual void position(const PositionAnswer& answer) = 0;
  virtual void no_fix(const NoFixAnswer& answer) = 0;
  virtual void refuse(const InputRefusal& refusal) = 0;
};

// The refusal an evicted frame is reported with; `advice` (may be empty)
// says what the robot can do about it.
InputRefusal frame_dropped(std::uint64_t frame_id, std::size_t max_frames, const std::string& advice);

}  // namespace vlp::server
