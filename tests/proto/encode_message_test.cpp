// The protocol's one encoder (proto/encode_message.h): a header the reader
// accepts, the body that parses back, and the limit checked first.
#include "proto/encode_message.h"

#include <gtest/gtest.h>

#include <span>

#include "proto/conversions.h"
#include "vlp/v1/robot.pb.h"

namespace vlp::proto {
namespace {

TEST(EncodeMessage, FramesABodyThatParsesBack) {
  v1::Ping ping;
  ping.set_nonce(7);
  Expected<std::vector<std::uint8_t>> encoded = encode_message(MessageType::kPing, ping);
  ASSERT_TRUE(encoded) << encoded.error().message;
  ASSERT_GE(encoded->size(), kHeaderBytes);
  const HeaderResult header = parse_header(std::span<const std::uint8_t, kHeaderBytes>(encoded->data(), kHeaderBytes),
                                           kDefaultMaxBodyBytes);
  ASSERT_TRUE(header.ok) << header.error.message;
  EXPECT_EQ(header.header.type, MessageType::kPing);
  EXPECT_EQ(header.header.body_bytes, encoded->size() - kHeaderBytes);
  Expected<v1::Ping> parsed = parse<v1::Ping>(std::span<const std::uint8_t>(*encoded).subspan(kHeaderBytes));
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->nonce(), 7u);
}

TEST(EncodeMessage, RefusesABodyOverTheLimit) {
  v1::Error error;
  error.set_message(std::string(100, 'x'));
  Expected<std::vector<std::uint8_t>> encoded = encode_message(MessageType::kError, error, 50);
  ASSERT_FALSE(encoded);
  EXPECT_EQ(encoded.error().code, ErrorCode::kLimitExceeded);
}

}  // namespace
}  // namespace vlp::proto
