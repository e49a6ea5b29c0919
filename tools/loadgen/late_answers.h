#pragma once
// Answers slower than a threshold, grouped into bursts by when their frames
// were sent: runs of consecutive windows (100 ms by default) that hold any.
// A machine that froze shows up as one burst per freeze (the frames in
// flight, then the backlog the server works off after it); a server short
// of CPU shows up as a steady trickle of small bursts.
//
// Pure: values in, values out.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace vlp::loadgen {

struct LateBurst {
  std::uint32_t first_window_ms = 0;  // start of its first window, ms after the run's epoch
  std::uint32_t end_ms = 0;           // end of its last window
  std::size_t answers = 0;            // late answers in it
  std::uint32_t worst_us = 0;
};

struct LateAnswers {
  std::size_t late = 0;     // answers over the threshold
  std::size_t samples = 0;  // answers in all
  std::vector<LateBurst> bursts;  // in time order
};

// latencies_us[i] is the answer to the frame sent at sent_ms[i] (the two
// spans have one size; extra entries of the longer one are ignored).
// window_ms >= 1.
LateAnswers find_late_answers(std::span<const std::uint32_t> latencies_us, std::span<const std::uint32_t> sent_ms,
                              std::uint32_t late_us, std::uint32_t window_ms = 100);

// The `count` bursts with the most answers, in time order.
std::vector<LateBurst> largest_bursts(const std::vector<LateBurst>& bursts, std::size_t count);

}  // namespace vlp::loadgen
