#include "proto/encode_message.h"

#include <string>

#include "proto/conversions.h"

namespace vlp::proto {

Expected<std::vector<std::uint8_t>> encode_message(MessageType type, const google::protobuf::MessageLite& message,
                                                   std::size_t max_body_bytes) {
  Expected<std::string> body = serialize(message, max_body_bytes);
  if (!body) return body.error();
  return encode_frame(type, *body);
}

}  // namespace vlp::proto
