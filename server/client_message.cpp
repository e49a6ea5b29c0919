#include "server/client_message.h"

#include "proto/conversions.h"

namespace vlp::server {
namespace {

template <typename Message>
ParsedClientMessage parse_as(std::span<const std::uint8_t> body) {
  Message message;
  if (Status status = proto::parse_into(body, message); !status.ok()) {
    return Refusal{v1::RESULT_CODE_MALFORMED_MESSAGE, status.error().message, 0, false};
  }
  return ClientMessage(std::move(message));
}

}  // namespace

ParsedClientMessage parse_client_message(proto::MessageType type, std::span<const std::uint8_t> body) {
  using proto::MessageType;
  switch (type) {
    case MessageType::kHello: return parse_as<v1::Hello>(body);
    case MessageType::kFrame: return parse_as<v1::Frame>(body);
    case MessageType::kYaw: return parse_as<v1::Yaw>(body);
    case MessageType::kOdometry: return parse_as<v1::Odometry>(body);
    case MessageType::kSlamPose: return parse_as<v1::SlamPose>(body);
    case MessageType::kPing: return parse_as<v1::Ping>(body);
    case MessageType::kPong: return parse_as<v1::Pong>(body);
    case MessageType::kError: return parse_as<v1::Error>(body);
    case MessageType::kAdminRequest: return parse_as<v1::AdminRequest>(body);
    case MessageType::kHelloReply:
    case MessageType::kPosition:
    case MessageType::kNoFix:
    case MessageType::kAdminReply:
      return Refusal{v1::RESULT_CODE_UNKNOWN_MESSAGE_TYPE,
                     std::string("message type ") + proto::to_string(type) + " is sent by the server, not to it", 0,
                     false};
  }
  return Refusal{v1::RESULT_CODE_UNKNOWN_MESSAGE_TYPE, "unknown message type", 0, true};
}

Refusal refusal_for(proto::FramingError error, std::string message) {
  v1::ResultCode code = v1::RESULT_CODE_BAD_MAGIC;
  switch (error) {
    case proto::FramingError::kBadMagic: code = v1::RESULT_CODE_BAD_MAGIC; break;
    case proto::FramingError::kUnsupportedVersion: code = v1::RESULT_CODE_UNSUPPORTED_VERSION; break;
    case proto::FramingError::kUnknownMessageType: code = v1::RESULT_CODE_UNKNOWN_MESSAGE_TYPE; break;
    case proto::FramingError::kMessageTooLarge: code = v1::RESULT_CODE_MESSAGE_TOO_LARGE; break;
  }
  return Refusal{code, std::move(message), 0, true};
}

}  // namespace vlp::server
