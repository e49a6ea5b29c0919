#include "server/drop_oldest_queue.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

TEST(DropOldestQueue, EvictsTheOldestWhenFullAndKeepsOrder) {
  DropOldestQueue<int> q(3);
  EXPECT_FALSE(q.push(1));
  EXPECT_FALSE(q.push(2));
  EXPECT_FALSE(q.push(3));
  const std::optional<int> evicted = q.push(4);
  ASSERT_TRUE(evicted);
  EXPECT_EQ(*evicted, 1);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), 3);
  EXPECT_EQ(q.pop(), 4);
  EXPECT_FALSE(q.pop());
}

TEST(DropOldestQueue, ZeroCapacityStillHoldsTheNewest) {
  DropOldestQueue<int> q(0);
  EXPECT_FALSE(q.push(1));
  EXPECT_EQ(q.push(2), 1);
  EXPECT_EQ(q.pop(), 2);
}

}  // namespace
}  // namespace vlp::server
