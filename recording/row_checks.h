#pragma once
// Value and order rules for rows of the recording's CSVs, shared by the
// readers (which report them with file and line) and the writers (which
// refuse to write a row a reader would reject). Internal to recording/.

#include <optional>
#include <string>
#include <string_view>

#include "core/pose.h"
#include "recording/recording_types.h"

namespace vlp {

struct RowProblem {
  std::string_view field;  // the CSV column name
  std::string what;
};

// Finite, within the kMax... limits, non-negative times, roi offsets and
// sizes, image paths inside the recording.
std::optional<RowProblem> check_row(const FrameRow& row);
std::optional<RowProblem> check_row(const YawRow& row);
std::optional<RowProblem> check_row(const OdomRow& row);
std::optional<RowProblem> check_row(const PoseRow& row);
std::optional<RowProblem> check_row(const PositionRow& row);
std::optional<RowProblem> check_row(const DetectionRow& row);

// Crops of one frame and detections in one frame share its t_ns; a tool
// may report positions from two sources for one instant. Sensor streams
// must strictly increase.
template <typename Row>
inline constexpr bool kStrictlyIncreasingTime = true;
template <>
inline constexpr bool kStrictlyIncreasingTime<FrameRow> = false;
template <>
inline constexpr bool kStrictlyIncreasingTime<PositionRow> = false;
template <>
inline constexpr bool kStrictlyIncreasingTime<DetectionRow> = false;

// Why `current` may not follow `previous`, or nullopt.
std::optional<std::string> time_order_problem(TimeNs previous_t_ns, TimeNs current_t_ns, bool strictly_increasing);

}  // namespace vlp
