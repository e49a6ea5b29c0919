// Framing against hand-built byte sequences: every header field and every
// way a stream can break.
#include "proto/framing.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vlp::proto {
namespace {

std::array<std::uint8_t, kHeaderBytes> header(std::uint8_t m0, std::uint8_t m1, std::uint8_t version,
                                              std::uint8_t type, std::uint32_t length) {
  return {m0, m1, version, type, static_cast<std::uint8_t>(length >> 24),
          static_cast<std::uint8_t>(length >> 16), static_cast<std::uint8_t>(length >> 8),
          static_cast<std::uint8_t>(length)};
}

TEST(Framing, EncodesTheDocumentedLayout) {
  const auto bytes = encode_header(MessageType::kFrame, 0x01020304u);
  const std::array<std::uint8_t, kHeaderBytes> expected{'V', 'L', 1, 3, 1, 2, 3, 4};
  EXPECT_EQ(bytes, expected);
}

TEST(Framing, ParsesWhatItEncodes) {
  for (std::uint8_t t = 1; t <= 13; ++t) {
    const auto bytes = encode_header(static_cast<MessageType>(t), 1234);
    const HeaderResult parsed = parse_header(bytes, kDefaultMaxBodyBytes);
    ASSERT_TRUE(parsed.ok) << parsed.error.message;
    EXPECT_EQ(static_cast<std::uint8_t>(parsed.header.type), t);
    EXPECT_EQ(parsed.header.body_bytes, 1234u);
  }
}

TEST(Framing, RejectsBadMagic) {
  const HeaderResult parsed = parse_header(header('G', 'E', 1, 3, 10), kDefaultMaxBodyBytes);
  ASSERT_FALSE(parsed.ok);
  EXPECT_EQ(parsed.error.error, FramingError::kBadMagic);
  EXPECT_NE(parsed.error.message.find("0x71"), std::string::npos) << parsed.error.message;
}

TEST(Framing, RejectsOtherVersions) {
  const HeaderResult parsed = parse_header(header('V', 'L', 2, 3, 10), kDefaultMaxBodyBytes);
  ASSERT_FALSE(parsed.ok);
  EXPECT_EQ(parsed.error.error, FramingError::kUnsupportedVersion);
  EXPECT_NE(parsed.error.message.find("version 2"), std::string::npos) << parsed.error.message;
}

TEST(Framing, RejectsUnknownTypes) {
  for (std::uint8_t t : {std::uint8_t{0}, std::uint8_t{14}, std::uint8_t{255}}) {
    const HeaderResult parsed = parse_header(header('V', 'L', 1, t, 10), kDefaultMaxBodyBytes);
    ASSERT_FALSE(parsed.ok);
    EXPECT_EQ(parsed.error.error, FramingError::kUnknownMessageType);
  }
}

TEST(Framing, LengthLimitIsInclusiveAndCappedByTheAbsoluteMaximum) {
  EXPECT_TRUE(parse_header(header('V', 'L', 1, 3, 1000), 1000).ok);
  const HeaderResult over = parse_header(header('V', 'L', 1, 3, 1001), 1000);
  ASSERT_FALSE(over.ok);
  EXPECT_EQ(over.error.error, FramingError::kMessageTooLarge);
  EXPECT_NE(over.error.message.find("1001"), std::string::npos);
  // A server configured above the absolute maximum still refuses past it.
  EXPECT_FALSE(parse_header(header('V', 'L', 1, 3, kAbsoluteMaxBodyBytes + 1), 0xffffffffu).ok);
  EXPECT_FALSE(parse_header(header('V', 'L', 1, 3, 0xffffffffu), 0xffffffffu).ok);
}

TEST(FrameSplitter, ReassemblesMessagesSplitAtEveryByte) {
  std::vector<std::uint8_t> stream;
  for (const std::string body : {"", "a", "hello world"}) {
    const auto frame = encode_frame(MessageType::kYaw, body);
    stream.insert(stream.end(), frame.begin(), frame.end());
  }
  for (std::size_t chunk = 1; chunk <= stream.size(); ++chunk) {
    FrameSplitter splitter;
    std::vector<FrameSplitter::Message> messages;
    for (std::size_t i = 0; i < stream.size(); i += chunk) {
      const std::size_t n = std::min(chunk, stream.size() - i);
      ASSERT_TRUE(splitter.feed({stream.data() + i, n}).ok());
      for (auto& m : splitter.take_messages()) messages.push_back(std::move(m));
    }
    ASSERT_EQ(messages.size(), 3u) << "chunk " << chunk;
    EXPECT_TRUE(messages[0].body.empty());
    EXPECT_EQ(std::string(messages[2].body.begin(), messages[2].body.end()), "hello world");
    EXPECT_EQ(messages[1].type, MessageType::kYaw);
  }
}

TEST(FrameSplitter, HoldsATruncatedMessageUntilItCompletes) {
  const auto frame = encode_frame(MessageType::kPing, "abcdef");
  FrameSplitter splitter;
  ASSERT_TRUE(splitter.feed({frame.data(), frame.size() - 1}).ok());
  EXPECT_TRUE(splitter.take_messages().empty());
  ASSERT_TRUE(splitter.feed({frame.data() + frame.size() - 1, 1}).ok());
  EXPECT_EQ(splitter.take_messages().size(), 1u);
}

TEST(FrameSplitter, FailsForGoodOnABrokenHeader) {
  FrameSplitter splitter(100);
  const auto too_large = header('V', 'L', 1, 3, 101);
  const Status status = splitter.feed(too_large);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::kLimitExceeded);
  EXPECT_TRUE(splitter.failed());
  EXPECT_EQ(splitter.error(), FramingError::kMessageTooLarge);
  const auto good = encode_frame(MessageType::kPing, "x");
  EXPECT_FALSE(splitter.feed(good).ok());
  EXPECT_TRUE(splitter.take_messages().empty());
}

}  // namespace
}  // namespace vlp::proto
