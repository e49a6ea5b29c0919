// The drop-oldest FIFO shared by the server's frames in flight and the
// SDK's outbox (core/drop_oldest_queue.h).
#include "core/drop_oldest_queue.h"

#include <memory>

#include <gtest/gtest.h>

namespace vlp {
namespace {

TEST(DropOldestQueue, KeepsOrderBelowCapacity) {
  DropOldestQueue<int> queue(3);
  EXPECT_FALSE(queue.push(1));
  EXPECT_FALSE(queue.push(2));
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_EQ(queue.pop(), 1);
  EXPECT_EQ(queue.pop(), 2);
  EXPECT_FALSE(queue.pop());
  EXPECT_EQ(queue.dropped(), 0u);
}

TEST(DropOldestQueue, DropsOldestFirstAndCountsIt) {
  DropOldestQueue<int> queue(2);
  (void)queue.push(1);
  (void)queue.push(2);
  EXPECT_EQ(queue.push(3), 1);  // the oldest comes back to the caller
  EXPECT_EQ(queue.push(4), 2);
  EXPECT_EQ(queue.dropped(), 2u);
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_EQ(queue.pop(), 3);
  EXPECT_EQ(queue.pop(), 4);
}

TEST(DropOldestQueue, AFullQueueKeepsItsCapacityAndOrder) {
  DropOldestQueue<int> queue(3);
  for (int i = 1; i <= 3; ++i) EXPECT_FALSE(queue.push(i));
  EXPECT_EQ(queue.push(4), 1);
  EXPECT_EQ(queue.size(), 3u);
  EXPECT_EQ(queue.front(), 2);
  EXPECT_EQ(queue.back(), 4);
  EXPECT_EQ(queue.pop(), 2);
  EXPECT_EQ(queue.pop(), 3);
  EXPECT_EQ(queue.pop(), 4);
  EXPECT_FALSE(queue.pop());
}

TEST(DropOldestQueue, ZeroCapacityDropsEverything) {
  DropOldestQueue<int> queue(0);
  EXPECT_EQ(queue.push(5), 5);
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.dropped(), 1u);
}

TEST(DropOldestQueue, MovesOnlyTypes) {
  DropOldestQueue<std::unique_ptr<int>> queue(1);
  (void)queue.push(std::make_unique<int>(1));
  auto dropped = queue.push(std::make_unique<int>(2));
  ASSERT_TRUE(dropped);
  EXPECT_EQ(**dropped, 1);
  EXPECT_EQ(**queue.pop(), 2);
}

TEST(DropOldestQueue, ClearKeepsTheDropCount) {
  DropOldestQueue<int> queue(1);
  (void)queue.push(1);
  (void)queue.push(2);
  queue.clear();
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.dropped(), 1u);
}

}  // namespace
}  // namespace vlp
