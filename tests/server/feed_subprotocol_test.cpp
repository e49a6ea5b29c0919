// A browser's credential as a Sec-WebSocket-Protocol value.
#include "server/feed_subprotocol.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(FeedSubprotocolTest, TheCredentialAndTheFeedProtocolAreRead) {
  const FeedSubprotocols p = parse_feed_subprotocols("vlp.feed.v1, vlp.bearer.vlp1.00ab.s3cr-t_x");
  EXPECT_TRUE(p.error.empty()) << p.error;
  EXPECT_TRUE(p.offered_feed);
  EXPECT_EQ(p.credential, "vlp1.00ab.s3cr-t_x");
}

TEST(FeedSubprotocolTest, OtherValuesAreIgnored) {
  const FeedSubprotocols p = parse_feed_subprotocols(" chat ,vlp.feed.v1,,");
  EXPECT_TRUE(p.error.empty()) << p.error;
  EXPECT_TRUE(p.offered_feed);
  EXPECT_TRUE(p.credential.empty());
}

TEST(FeedSubprotocolTest, BadOffersAreRefusedWithoutRepeatingTheCredential) {
  for (const char* header : {"vlp.bearer.secret-one", "vlp.feed.v1, vlp.bearer.", "vlp.feed.v1, vlp.bearer.a, vlp.bearer.b",
                             "a,b,c,d,e,f,g,h,vlp.feed.v1"}) {
    const FeedSubprotocols p = parse_feed_subprotocols(header);
    EXPECT_FALSE(p.error.empty()) << header;
    EXPECT_EQ(p.error.find("secret-one"), std::string::npos) << p.error;
  }
}

}  // namespace
}  // namespace vlp::server
