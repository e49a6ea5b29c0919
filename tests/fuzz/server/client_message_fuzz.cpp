// The session's message handling without a socket: the first byte picks a
// message type, the rest is its body. Every client message type is parsed,
// and the parsed sensor messages and Hello go through the same checks the
// session applies. Nothing here may crash, whatever the bytes.
#include <cstddef>
#include <cstdint>
#include <variant>

#include "server/client_message.h"
#include "server/handshake.h"
#include "server/sensor_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (!vlp::proto::is_known_message_type(data[0])) return 0;
  const auto type = static_cast<vlp::proto::MessageType>(data[0]);
  vlp::server::ParsedClientMessage parsed = vlp::server::parse_client_message(type, {data + 1, size - 1});
  auto* message = std::get_if<vlp::server::ClientMessage>(&parsed);
  if (message == nullptr) return 0;
  vlp::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = camera.fy_px = 500;
  camera.cx_px = 320;
  camera.cy_px = 240;
  camera.line_time_s = 20e-6;
  camera.exposure_s = 1e-4;
  vlp::server::SensorStreamChecks checks(camera, vlp::server::SessionLimits{});
  if (auto* hello = std::get_if<vlp::v1::Hello>(message)) {
    (void)vlp::server::check_hello(*hello, vlp::SyncPolicy::kInterpolate);
  } else if (auto* frame = std::get_if<vlp::v1::Frame>(message)) {
    (void)checks.check_frame(*frame);
  } else if (auto* yaw = std::get_if<vlp::v1::Yaw>(message)) {
    (void)checks.check_yaw(*yaw);
  } else if (auto* odometry = std::get_if<vlp::v1::Odometry>(message)) {
    (void)checks.check_odometry(*odometry);
  }
  return 0;
}
