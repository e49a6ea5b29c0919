#pragma once
// The range of time stamps the core accepts, and differences of stamps
// that cannot overflow.
//
// Why: a stamp is a robot's int64 nanoseconds and reaches the core from the
// network. Two stamps near opposite ends of int64 differ by more than int64
// holds (signed overflow: undefined behaviour, in practice a wrapped
// difference that passes a "within max_wait_ns" test). Within
// +-kMaxAbsTimeNs (2^62 ns, ~146 years) any difference of two stamps fits,
// with room for the offsets added to them (a frame's readout, a sync
// wait); the differences below saturate as well, so no caller depends on
// its inputs having been checked.
//
// The server's wire edge is narrower (server/sensor_checks.h: 0 < t_ns < 2^62).
//
// Thread safety: pure functions.

#include <cstdint>
#include <limits>
#include <string>

#include "core/expected.h"
#include "core/pose.h"

namespace vlp {

inline constexpr TimeNs kMaxAbsTimeNs = TimeNs{1} << 62;

constexpr bool time_in_range(TimeNs t_ns) { return t_ns >= -kMaxAbsTimeNs && t_ns <= kMaxAbsTimeNs; }

// later - earlier, saturated to the int64 range instead of overflowing.
constexpr TimeNs elapsed_ns(TimeNs later, TimeNs earlier) {
  TimeNs out = 0;
  if (__builtin_sub_overflow(later, earlier, &out)) {
    return later > earlier ? std::numeric_limits<TimeNs>::max() : std::numeric_limits<TimeNs>::min();
  }
  return out;
}

// t + offset, saturated.
constexpr TimeNs offset_ns(TimeNs t_ns, TimeNs offset) {
  TimeNs out = 0;
  if (__builtin_add_overflow(t_ns, offset, &out)) {
    return offset > 0 ? std::numeric_limits<TimeNs>::max() : std::numeric_limits<TimeNs>::min();
  }
  return out;
}

// kInvalidArgument naming `what` and the stamp when it is outside the range.
inline Status check_time_range(const char* what, TimeNs t_ns) {
  if (time_in_range(t_ns)) return Status::Ok();
  return make_error(ErrorCode::kInvalidArgument, std::string(what) + " t_ns " + std::to_string(t_ns) +
                                                     " is outside +-2^62 ns, the range of time stamps");
}

}  // namespace vlp
