#pragma once
// Two runs' answers to one recording, compared row by row: the check that
// the server gives the answers vlp-replay gives, whatever the pace of the
// stream (issue 12). Rows are matched by t_ns (and, for two rows of one
// instant, by order); a row one run has and the other lacks is a mismatch,
// and so is a different source or LED set, or a pose further apart than
// the tolerance.
//
// Pure function of its arguments.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "recording/recording_types.h"

namespace vlp::evaluation {

struct ComparisonTolerance {
  double max_position_m = 1e-3;  // horizontal and vertical
  double max_yaw_rad = 0.01 * 3.14159265358979323846 / 180.0;
};

struct AnswerComparison {
  std::size_t rows_a = 0;
  std::size_t rows_b = 0;
  std::size_t matched = 0;          // same t_ns in both
  std::size_t only_in_a = 0;
  std::size_t only_in_b = 0;
  std::size_t source_differs = 0;   // vlp in one, odom in the other
  std::size_t leds_differ = 0;      // same source, other LEDs
  std::size_t pose_differs = 0;     // beyond the tolerance
  double max_position_diff_m = 0.0; // over matched rows of the same source
  double max_yaw_diff_rad = 0.0;
  std::vector<std::string> examples;  // the first few mismatches, in words

  bool same() const {
    return only_in_a == 0 && only_in_b == 0 && source_differs == 0 && leds_differ == 0 && pose_differs == 0;
  }
};

inline constexpr std::size_t kMaxComparisonExamples = 10;

// Both spans in t_ns order (as positions.csv is).
AnswerComparison compare_answers(std::span<const PositionRow> a, std::span<const PositionRow> b,
                                 const ComparisonTolerance& tolerance = {});

// One line: "same: 40 rows, max 0.000 mm / 0.0000 deg" or what differed.
std::string format_comparison(const AnswerComparison& comparison);

}  // namespace vlp::evaluation
