#pragma once
// The bodies a client may send, parsed without touching a socket, so that
// the session's message handling is unit-testable and fuzzable
// (tests/fuzz/server/). A body that does not parse as its type is refused
// with MALFORMED_MESSAGE (not fatal: the framing is intact, the session goes
// on); a type only the server sends is refused with UNKNOWN_MESSAGE_TYPE.
//
// Thread safety: pure functions.

#include <cstdint>
#include <span>
#include <string>
#include <variant>

#include "proto/framing.h"
#include "vlp/v1/admin.pb.h"
#include "vlp/v1/common.pb.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::server {

// Why a message was not accepted; sent back as an Error.
struct Refusal {
  v1::ResultCode code = v1::RESULT_CODE_INTERNAL;
  std::string message;
  std::uint64_t frame_id = 0;  // the frame it concerns, 0 if none
  bool fatal = false;          // the connection closes after the Error
};

using ClientMessage = std::variant<v1::Hello, v1::Frame, v1::Yaw, v1::Odometry, v1::SlamPose, v1::Ping, v1::Pong,
                                   v1::Error, v1::AdminRequest>;

using ParsedClientMessage = std::variant<ClientMessage, Refusal>;

ParsedClientMessage parse_client_message(proto::MessageType type, std::span<const std::uint8_t> body);

// The refusal a framing failure becomes (always fatal).
Refusal refusal_for(proto::FramingError error, std::string message);

}  // namespace vlp::server
