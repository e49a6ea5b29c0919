// Wrong credentials slow down per connection and per address, and an
// address that failed too often is locked out until it has forgotten one
// (server/credential_throttle.h).
#include "server/credential_throttle.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using namespace std::chrono_literals;
using Clock = CredentialThrottle::Clock;

CredentialThrottleLimits limits() {
  CredentialThrottleLimits l;
  l.first_delay_ms = 100;
  l.max_delay_ms = 1000;
  l.max_failures_per_address = 5;
  l.forget_interval_ms = 10'000;
  return l;
}

TEST(CredentialThrottle, DelaysDoubleUpToTheCap) {
  const auto l = limits();
  EXPECT_EQ(CredentialThrottle::delay_after(0, l), Clock::duration::zero());
  EXPECT_EQ(CredentialThrottle::delay_after(1, l), 100ms);
  EXPECT_EQ(CredentialThrottle::delay_after(2, l), 200ms);
  EXPECT_EQ(CredentialThrottle::delay_after(4, l), 800ms);
  EXPECT_EQ(CredentialThrottle::delay_after(5, l), 1000ms);
  EXPECT_EQ(CredentialThrottle::delay_after(1'000'000, l), 1000ms);
}

TEST(CredentialThrottle, ReconnectingDoesNotResetTheAddressCount) {
  CredentialThrottle t(limits());
  const auto t0 = Clock::now();
  // Each failure on a fresh connection (its first): the delay still grows.
  EXPECT_EQ(t.failed("10.0.0.9", 1, t0), 100ms);
  EXPECT_EQ(t.failed("10.0.0.9", 1, t0), 200ms);
  EXPECT_EQ(t.failed("10.0.0.9", 1, t0), 400ms);
  // Another address starts from the first delay.
  EXPECT_EQ(t.failed("10.0.0.7", 1, t0), 100ms);
  EXPECT_FALSE(t.locked_out("10.0.0.9", t0));
}

TEST(CredentialThrottle, AnAddressAtTheLimitIsLockedOutUntilItForgetsOne) {
  CredentialThrottle t(limits());
  const auto t0 = Clock::now();
  for (int i = 0; i < 5; ++i) t.failed("10.0.0.9", 1, t0);
  const auto lockout = t.locked_out("10.0.0.9", t0);
  ASSERT_TRUE(lockout);
  EXPECT_NEAR(std::chrono::duration<double>(lockout->wait).count(), 10.0, 0.01);
  EXPECT_TRUE(lockout->first);
  const auto again = t.locked_out("10.0.0.9", t0 + 9s);
  ASSERT_TRUE(again);
  EXPECT_FALSE(again->first) << "one log line per lockout, not per refusal";
  EXPECT_FALSE(t.locked_out("10.0.0.9", t0 + 10s + 1ms));
  EXPECT_FALSE(t.locked_out("10.0.0.1", t0));
  // One more failure locks it again: one guess per forget interval.
  t.failed("10.0.0.9", 1, t0 + 11s);
  EXPECT_TRUE(t.locked_out("10.0.0.9", t0 + 11s));
}

TEST(CredentialThrottle, KeepsABoundedNumberOfAddresses) {
  CredentialThrottle t(limits());
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < kMaxThrottledAddresses + 100; ++i) {
    t.failed("10." + std::to_string(i / 65536) + "." + std::to_string(i / 256 % 256) + "." + std::to_string(i % 256), 1,
             t0 + std::chrono::milliseconds(i));
  }
  EXPECT_LE(t.tracked_addresses(), kMaxThrottledAddresses);
}

}  // namespace
}  // namespace vlp::server
