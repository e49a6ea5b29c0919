// Accept failures back off (server/accept_backoff.h): descriptor exhaustion
// waits 100 ms growing to 1 s; a connection-level error retries at once.
#include "server/accept_backoff.h"

#include <cerrno>

#include <boost/asio/error.hpp>
#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using namespace std::chrono_literals;

boost::system::error_code system_error(int e) { return {e, boost::system::system_category()}; }

TEST(AcceptBackoff, OutOfDescriptorsWaitsLongerEachTimeUpToTheCap) {
  AcceptBackoff b("test listener");
  EXPECT_TRUE(is_resource_exhaustion(system_error(EMFILE)));
  EXPECT_TRUE(is_resource_exhaustion(system_error(ENFILE)));
  EXPECT_EQ(b.failed(system_error(EMFILE)), 100ms);
  EXPECT_EQ(b.failed(system_error(EMFILE)), 200ms);
  EXPECT_EQ(b.failed(system_error(ENFILE)), 400ms);
  EXPECT_EQ(b.failed(system_error(EMFILE)), 800ms);
  EXPECT_EQ(b.failed(system_error(EMFILE)), 1000ms);
  EXPECT_EQ(b.failed(system_error(EMFILE)), 1000ms);
  EXPECT_TRUE(b.in_episode());
  EXPECT_EQ(b.failures(), 6u);
}

TEST(AcceptBackoff, ASuccessEndsTheEpisode) {
  AcceptBackoff b("test listener");
  b.failed(system_error(EMFILE));
  b.failed(system_error(EMFILE));
  b.succeeded();
  EXPECT_FALSE(b.in_episode());
  EXPECT_EQ(b.failed(system_error(EMFILE)), 100ms);
}

TEST(AcceptBackoff, AConnectionResetInTheBacklogIsRetriedAtOnce) {
  AcceptBackoff b("test listener");
  EXPECT_EQ(b.failed(boost::asio::error::connection_aborted), 0ms);
  EXPECT_FALSE(b.in_episode());
  EXPECT_FALSE(is_resource_exhaustion(boost::asio::error::connection_aborted));
}

}  // namespace
}  // namespace vlp::server
