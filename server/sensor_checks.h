#pragma once
// Checks of a robot's sensor messages that are cheap enough for the I/O
// thread, so that a bad sample is answered at once with a specific code and
// never reaches the worker pool: finite values, time stamps that do not go
// backwards (per stream), and a Frame's declared crops within the session's
// limits (count, pixels, inside the sensor, encoding, a PNG header that
// agrees with the declared size). Pixels are decoded later, on the pool.
//
// None of these failures is fatal: the session goes on.
//
// Thread safety: none; one instance per session, used from its strand.

#include <optional>

#include "core/camera_model.h"
#include "core/pose.h"
#include "core/time_range.h"
#include "server/client_message.h"
#include "server/server_config.h"

namespace vlp::server {

// The robot time stamps the server takes (Yaw, Odometry, Frame, SlamPose):
// after 0 (a robot's clock counts from its boot or the epoch) and before
// 2^62 ns (~146 years), inside the core's range (core/time_range.h), so
// that no difference or offset of two stamps overflows on the way. Others
// are INVALID_VALUE, not fatal.
inline constexpr TimeNs kMinWireTimeNs = 1;
inline constexpr TimeNs kMaxWireTimeNs = kMaxAbsTimeNs - 1;

// nullopt: `t_ns` of `message` ("Yaw", "Frame", ...) is within the range.
std::optional<Refusal> check_wire_time(const char* message, TimeNs t_ns, std::uint64_t frame_id = 0);

class SensorStreamChecks {
 public:
  SensorStreamChecks(const CameraModel& camera, const SessionLimits& limits) : camera_(camera), limits_(limits) {}

  // nullopt: accepted (and the stream's newest time stamp advanced).
  std::optional<Refusal> check_yaw(const v1::Yaw& yaw);
  std::optional<Refusal> check_odometry(const v1::Odometry& odometry);
  std::optional<Refusal> check_frame(const v1::Frame& frame);

 private:
  CameraModel camera_;
  SessionLimits limits_;
  std::optional<TimeNs> last_yaw_t_ns_;
  std::optional<TimeNs> last_odometry_t_ns_;
  std::optional<TimeNs> last_frame_t_ns_;
};

}  // namespace vlp::server
