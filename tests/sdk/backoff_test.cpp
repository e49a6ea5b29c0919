#include "sdk/src/backoff.h"

#include <gtest/gtest.h>

namespace vlp::sdk::internal {
namespace {

using std::chrono::milliseconds;

TEST(Backoff, CeilingDoublesFromMinUpToMax) {
  Backoff backoff(milliseconds(100), milliseconds(1000), 1);
  const milliseconds expected[] = {milliseconds(100), milliseconds(200), milliseconds(400), milliseconds(800),
                                   milliseconds(1000), milliseconds(1000)};
  for (milliseconds ceiling : expected) {
    EXPECT_EQ(backoff.ceiling(), ceiling);
    (void)backoff.next();
  }
}

TEST(Backoff, AnExpectedRestartCapsTheNextWaitsThenTheScheduleGoesOn) {
  Backoff backoff(milliseconds(100), milliseconds(10'000), 3);
  for (int i = 0; i < 6; ++i) (void)backoff.next();  // ceiling 6400 ms by now
  ASSERT_EQ(backoff.ceiling(), milliseconds(6400));
  backoff.expect_restart(milliseconds(500), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(backoff.ceiling(), milliseconds(500)) << "wait " << i;
    EXPECT_LE(backoff.next(), milliseconds(500)) << "wait " << i;
  }
  // Four more failures counted meanwhile: the ceiling is where it would be.
  EXPECT_EQ(backoff.ceiling(), milliseconds(10'000));
  backoff.expect_restart(milliseconds(500), 4);
  backoff.reset();  // connected: the cap is spent with the schedule
  (void)backoff.next();
  (void)backoff.next();
  (void)backoff.next();
  EXPECT_EQ(backoff.ceiling(), milliseconds(800));
}

TEST(Backoff, ARestartCapAboveTheCeilingChangesNothing) {
  Backoff backoff(milliseconds(100), milliseconds(300), 3);
  backoff.expect_restart(milliseconds(500), 10);
  EXPECT_EQ(backoff.ceiling(), milliseconds(100));
  (void)backoff.next();
  (void)backoff.next();
  EXPECT_EQ(backoff.ceiling(), milliseconds(300)) << "max still bounds it";
}

TEST(Backoff, EveryWaitLiesInTheJitterBand) {
  Backoff backoff(milliseconds(50), milliseconds(5000), 42);
  for (int i = 0; i < 200; ++i) {
    const milliseconds ceiling = backoff.ceiling();
    const milliseconds wait = backoff.next();
    EXPECT_GE(wait, ceiling / 2) << "attempt " << i;
    EXPECT_LE(wait, ceiling) << "attempt " << i;
    EXPECT_LE(wait, milliseconds(5000));
  }
}

TEST(Backoff, JitterSpreadsAFleet) {
  // Robots that lost the server together must not retry together.
  Backoff a(milliseconds(1000), milliseconds(1000), 1);
  Backoff b(milliseconds(1000), milliseconds(1000), 2);
  int different = 0;
  for (int i = 0; i < 20; ++i) different += a.next() != b.next() ? 1 : 0;
  EXPECT_GT(different, 10);
}

TEST(Backoff, ResetStartsAgainFromMin) {
  Backoff backoff(milliseconds(100), milliseconds(10'000), 3);
  for (int i = 0; i < 5; ++i) (void)backoff.next();
  EXPECT_EQ(backoff.failures(), 5u);
  backoff.reset();
  EXPECT_EQ(backoff.ceiling(), milliseconds(100));
  EXPECT_LE(backoff.next(), milliseconds(100));
}

TEST(Backoff, ManyFailuresDoNotOverflow) {
  Backoff backoff(milliseconds(1), milliseconds(60'000), 4);
  for (int i = 0; i < 1000; ++i) (void)backoff.next();
  EXPECT_EQ(backoff.ceiling(), milliseconds(60'000));
}

TEST(Backoff, SameSeedSameSchedule) {
  Backoff a(milliseconds(10), milliseconds(10'000), 9);
  Backoff b(milliseconds(10), milliseconds(10'000), 9);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(a.next(), b.next());
}

}  // namespace
}  // namespace vlp::sdk::internal
