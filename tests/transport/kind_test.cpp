#include "transport/kind.h"

#include <gtest/gtest.h>

namespace vlp::transport {
namespace {

TEST(TransportKind, NamesRoundTripAndNothingElseParses) {
  EXPECT_EQ(parse_kind("tls"), Kind::kTls);
  EXPECT_EQ(parse_kind("plain"), Kind::kPlain);
  EXPECT_STREQ(to_string(Kind::kTls), "tls");
  EXPECT_STREQ(to_string(Kind::kPlain), "plain");
  for (const char* wrong : {"", "TLS", "ssl", "tcp", "plain "}) EXPECT_FALSE(parse_kind(wrong)) << wrong;
}

}  // namespace
}  // namespace vlp::transport
