#pragma once
// A wire message, framed (header and body) and ready to write: the one
// encoder of the protocol, for the server's replies and the SDK's messages
// alike. Nothing here touches a socket.
//
// Thread safety: a pure function.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/expected.h"
#include "proto/framing.h"

namespace google::protobuf {
class MessageLite;
}

namespace vlp::proto {

// `message` under `type`: kLimitExceeded if its body would be over
// `max_body_bytes` (or kAbsoluteMaxBodyBytes), checked before anything is
// allocated; kInternal if protobuf cannot serialise it.
Expected<std::vector<std::uint8_t>> encode_message(MessageType type, const google::protobuf::MessageLite& message,
                                                   std::size_t max_body_bytes = kAbsoluteMaxBodyBytes);

}  // namespace vlp::proto
