#include "server/wire_replies.h"

#include <chrono>

#include "proto/conversions.h"
#include "proto/encode_message.h"

namespace vlp::server {

std::vector<std::uint8_t> encode_reply(proto::MessageType type, const google::protobuf::MessageLite& message) {
  Expected<std::vector<std::uint8_t>> encoded = proto::encode_message(type, message);
  if (encoded) return std::move(*encoded);
  v1::Error error;
  error.set_code(v1::RESULT_CODE_INTERNAL);
  error.set_message("server could not serialise a " + std::string(proto::to_string(type)) + ": " +
                    encoded.error().message);
  return proto::encode_frame(proto::MessageType::kError, error.SerializeAsString());
}

std::vector<std::uint8_t> encode_error(v1::ResultCode code, const std::string& message, std::uint64_t frame_id,
                                       bool fatal) {
  v1::Error error;
  error.set_code(code);
  error.set_message(message);
  error.set_frame_id(frame_id);
  error.set_fatal(fatal);
  return encode_reply(proto::MessageType::kError, error);
}

std::vector<std::uint8_t> encode_error(const Refusal& refusal) {
  return encode_error(refusal.code, refusal.message, refusal.frame_id, refusal.fatal);
}

std::int64_t server_time_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace vlp::server
