#include "proto/framing.h"

#include <algorithm>
#include <cstring>

namespace vlp::proto {

const char* to_string(MessageType type) {
  switch (type) {
    case MessageType::kHello: return "Hello";
    case MessageType::kHelloReply: return "HelloReply";
    case MessageType::kFrame: return "Frame";
    case MessageType::kYaw: return "Yaw";
    case MessageType::kOdometry: return "Odometry";
    case MessageType::kSlamPose: return "SlamPose";
    case MessageType::kPosition: return "Position";
    case MessageType::kNoFix: return "NoFix";
    case MessageType::kError: return "Error";
    case MessageType::kPing: return "Ping";
    case MessageType::kPong: return "Pong";
    case MessageType::kAdminRequest: return "AdminRequest";
    case MessageType::kAdminReply: return "AdminReply";
  }
  return "unknown";
}

bool is_known_message_type(std::uint8_t value) {
  return value >= static_cast<std::uint8_t>(MessageType::kHello) &&
         value <= static_cast<std::uint8_t>(MessageType::kAdminReply);
}

const char* to_string(FramingError error) {
  switch (error) {
    case FramingError::kBadMagic: return "bad magic";
    case FramingError::kUnsupportedVersion: return "unsupported protocol version";
    case FramingError::kUnknownMessageType: return "unknown message type";
    case FramingError::kMessageTooLarge: return "message too large";
  }
  return "unknown framing error";
}

HeaderResult parse_header(std::span<const std::uint8_t, kHeaderBytes> bytes,
                          std::uint32_t max_body_bytes) {
  HeaderResult result;
  if (bytes[0] != kMagic0 || bytes[1] != kMagic1) {
    result.error = {FramingError::kBadMagic,
                    "header starts with bytes 0x" + std::to_string(bytes[0]) + " 0x" +
                        std::to_string(bytes[1]) + ", expected 'V' 'L' (86 76)"};
    return result;
  }
  if (bytes[2] != kProtocolVersion) {
    result.error = {FramingError::kUnsupportedVersion,
                    "protocol version " + std::to_string(bytes[2]) + " is not supported; this server speaks " +
                        std::to_string(kProtocolVersion)};
    return result;
  }
  if (!is_known_message_type(bytes[3])) {
    result.error = {FramingError::kUnknownMessageType,
                    "message type " + std::to_string(bytes[3]) + " is unknown"};
    return result;
  }
  const std::uint32_t length = (std::uint32_t{bytes[4]} << 24) | (std::uint32_t{bytes[5]} << 16) |
                               (std::uint32_t{bytes[6]} << 8) | std::uint32_t{bytes[7]};
  const std::uint32_t limit = std::min(max_body_bytes, kAbsoluteMaxBodyBytes);
  if (length > limit) {
    result.error = {FramingError::kMessageTooLarge,
                    "message body of " + std::to_string(length) + " bytes exceeds the limit of " +
                        std::to_string(limit) + " bytes"};
    return result;
  }
  result.ok = true;
  result.header = FrameHeader{static_cast<MessageType>(bytes[3]), length};
  return result;
}

std::array<std::uint8_t, kHeaderBytes> encode_header(MessageType type, std::uint32_t body_bytes) {
  return {kMagic0,
          kMagic1,
          kProtocolVersion,
          static_cast<std::uint8_t>(type),
          static_cast<std::uint8_t>(body_bytes >> 24),
          static_cast<std::uint8_t>(body_bytes >> 16),
          static_cast<std::uint8_t>(body_bytes >> 8),
          static_cast<std::uint8_t>(body_bytes)};
}

std::vector<std::uint8_t> encode_frame(MessageType type, std::string_view body) {
  std::vector<std::uint8_t> out(kHeaderBytes + body.size());
  const auto header = encode_header(type, static_cast<std::uint32_t>(body.size()));
  std::copy(header.begin(), header.end(), out.begin());
  if (!body.empty()) std::memcpy(out.data() + kHeaderBytes, body.data(), body.size());
  return out;
}

Status FrameSplitter::feed(std::span<const std::uint8_t> bytes) {
  if (failed_) return make_error(ErrorCode::kParseError, "stream framing already failed");
  pending_.insert(pending_.end(), bytes.begin(), bytes.end());
  std::size_t offset = 0;
  while (pending_.size() - offset >= kHeaderBytes) {
    const std::span<const std::uint8_t, kHeaderBytes> header_bytes(pending_.data() + offset,
                                                                   kHeaderBytes);
    const HeaderResult header = parse_header(header_bytes, max_body_bytes_);
    if (!header.ok) {
      failed_ = true;
      error_ = header.error.error;
      pending_.clear();
      return make_error(header.error.error == FramingError::kMessageTooLarge
                            ? ErrorCode::kLimitExceeded
                            : ErrorCode::kParseError,
                        header.error.message);
    }
    const std::size_t total = kHeaderBytes + header.header.body_bytes;
    if (pending_.size() - offset < total) break;
    const auto body_begin = pending_.begin() + static_cast<std::ptrdiff_t>(offset + kHeaderBytes);
    ready_.push_back(Message{header.header.type,
                             std::vector<std::uint8_t>(body_begin, body_begin + header.header.body_bytes)});
    offset += total;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(offset));
  return Status::Ok();
}

std::vector<FrameSplitter::Message> FrameSplitter::take_messages() {
  std::vector<Message> out;
  out.swap(ready_);
  return out;
}

}  // namespace vlp::proto
