#pragma once
// Encoded server messages (header + body, ready to write). Serialisation
// cannot fail for these messages in practice; if it ever did, an INTERNAL
// Error takes the message's place so the peer still hears something.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <vector>

#include "google/protobuf/message_lite.h"
#include "proto/framing.h"
#include "server/client_message.h"

namespace vlp::server {

// proto::encode_message, or an INTERNAL Error in the message's place.
std::vector<std::uint8_t> encode_reply(proto::MessageType type, const google::protobuf::MessageLite& message);
std::vector<std::uint8_t> encode_error(const Refusal& refusal);
std::vector<std::uint8_t> encode_error(v1::ResultCode code, const std::string& message, std::uint64_t frame_id,
                                       bool fatal);

// Nanoseconds of the server's CLOCK_REALTIME (HelloReply, Pong stamps).
std::int64_t server_time_ns();

}  // namespace vlp::server
