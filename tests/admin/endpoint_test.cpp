#include "admin/endpoint.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vlp::admin {
namespace {

using ::testing::HasSubstr;

TEST(Endpoint, ParsesHostAndPort) {
  Expected<Endpoint> e = parse_endpoint("server.lan:7701");
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_EQ(e->host, "server.lan");
  EXPECT_EQ(e->port, 7701);
  EXPECT_EQ(to_string(*e), "server.lan:7701");
}

TEST(Endpoint, ParsesBracketedIpv6) {
  Expected<Endpoint> e = parse_endpoint("[::1]:7700");
  ASSERT_TRUE(e.ok()) << e.error().message;
  EXPECT_EQ(e->host, "::1");
  EXPECT_EQ(to_string(*e), "[::1]:7700");
}

TEST(Endpoint, RefusesWhatIsNotHostColonPort) {
  for (const char* bad : {"", "host", "host:", ":7700", "host:0", "host:65536", "host:77x", "::1:7700", "[::1]7700",
                          "[::1:7700", "host:-1"}) {
    Expected<Endpoint> e = parse_endpoint(bad);
    ASSERT_FALSE(e.ok()) << bad;
    EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
    EXPECT_THAT(e.error().message, HasSubstr(std::string("'") + bad + "'"));
  }
}

}  // namespace
}  // namespace vlp::admin
