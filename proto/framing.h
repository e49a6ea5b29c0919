#pragma once
// Length-prefixed framing of the wire protocol (docs/protocol.md):
//
//   offset 0  u8[2]  magic 'V' 'L'
//   offset 2  u8     protocol version (1)
//   offset 3  u8     message type (MessageType)
//   offset 4  u32    body length in bytes, big-endian
//   offset 8  body   one protobuf message of that type
//
// The header is checked in full (magic, version, known type, length within
// the limit) before a single byte of the body is allocated. Nothing here
// touches a socket, so it is unit-testable and fuzzable.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/expected.h"

namespace vlp::proto {

inline constexpr std::uint8_t kMagic0 = 'V';
inline constexpr std::uint8_t kMagic1 = 'L';
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kHeaderBytes = 8;
// Upper bound of any limit a server may configure; the default is lower.
inline constexpr std::uint32_t kAbsoluteMaxBodyBytes = 64u << 20;
inline constexpr std::uint32_t kDefaultMaxBodyBytes = 4u << 20;
// Until a connection has presented an accepted credential (in a Hello or an
// AdminRequest), a body may be at most this; a larger
// one is refused from its header with MESSAGE_TOO_LARGE (docs/protocol.md).
inline constexpr std::uint32_t kMaxBodyBytesBeforeHandshake = 64u << 10;

enum class MessageType : std::uint8_t {
  kHello = 1,
  kHelloReply = 2,
  kFrame = 3,
  kYaw = 4,
  kOdometry = 5,
  kSlamPose = 6,
  kPosition = 7,
  kNoFix = 8,
  kError = 9,
  kPing = 10,
  kPong = 11,
  kAdminRequest = 12,
  kAdminReply = 13,
};

const char* to_string(MessageType type);
bool is_known_message_type(std::uint8_t value);

// Why a header was refused; each maps to one wire ResultCode.
enum class FramingError {
  kBadMagic,
  kUnsupportedVersion,
  kUnknownMessageType,
  kMessageTooLarge,
};

const char* to_string(FramingError error);

struct FrameHeader {
  MessageType type = MessageType::kHello;
  std::uint32_t body_bytes = 0;
};

struct HeaderError {
  FramingError error;
  std::string message;  // names the offending byte or length
};

// Parses and validates a header. max_body_bytes is the session's limit.
// On failure returns the reason; on success the header.
struct HeaderResult {
  bool ok = false;
  FrameHeader header;
  HeaderError error{FramingError::kBadMagic, {}};
};
HeaderResult parse_header(std::span<const std::uint8_t, kHeaderBytes> bytes,
                          std::uint32_t max_body_bytes);

std::array<std::uint8_t, kHeaderBytes> encode_header(MessageType type, std::uint32_t body_bytes);

// Header + body in one buffer, ready to write. body must be at most
// kAbsoluteMaxBodyBytes (checked by the caller's serializer).
std::vector<std::uint8_t> encode_frame(MessageType type, std::string_view body);

// Splits a byte stream into frames for readers that receive arbitrary
// chunks (the SDK, the fuzzer). Not thread-safe.
class FrameSplitter {
 public:
  explicit FrameSplitter(std::uint32_t max_body_bytes = kDefaultMaxBodyBytes)
      : max_body_bytes_(max_body_bytes) {}

  struct Message {
    MessageType type;
    std::vector<std::uint8_t> body;
  };

  // Appends bytes. After an error the splitter stays failed: a stream whose
  // framing broke cannot be resynchronised.
  Status feed(std::span<const std::uint8_t> bytes);
  // Moves out the complete messages found so far.
  std::vector<Message> take_messages();
  bool failed() const { return failed_; }
  // The framing error if failed().
  FramingError error() const { return error_; }

 private:
  std::uint32_t max_body_bytes_;
  std::vector<std::uint8_t> pending_;
  std::vector<Message> ready_;
  bool failed_ = false;
  FramingError error_ = FramingError::kBadMagic;
};

}  // namespace vlp::proto
