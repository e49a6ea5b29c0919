// The worker pools' priority (server/thread_priority.h): every thread of a
// pool is lowered by exactly the increment, the caller's is not, and a
// value outside 0..19 is refused by name.
#include "server/thread_priority.h"

#include <mutex>
#include <set>
#include <thread>

#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>
#include <gtest/gtest.h>

namespace vlp::server {
namespace {

// The nice values the pool's threads report, from `tasks` tasks held
// until all have run, so every thread takes at least one.
std::set<int> pool_nice_values(boost::asio::thread_pool& pool, int tasks) {
  std::mutex mutex;
  std::set<int> seen;
  for (int i = 0; i < tasks; ++i) {
    boost::asio::post(pool, [&] {
      const int nice = current_thread_nice();
      std::lock_guard lock(mutex);
      seen.insert(nice);
    });
  }
  pool.wait();
  return seen;
}

TEST(ThreadPriority, EveryThreadOfThePoolIsLoweredAndTheCallerIsNot) {
  const int base = current_thread_nice();
  if (base + 3 > kMaxWorkerNice) GTEST_SKIP() << "this process already runs at nice " << base;
  boost::asio::thread_pool pool(3);
  ASSERT_TRUE(lower_pool_priority(pool, 3, 3).ok());
  EXPECT_EQ(pool_nice_values(pool, 64), std::set<int>{base + 3});
  EXPECT_EQ(current_thread_nice(), base);
}

TEST(ThreadPriority, ZeroLeavesThePoolAlone) {
  const int base = current_thread_nice();
  boost::asio::thread_pool pool(2);
  ASSERT_TRUE(lower_pool_priority(pool, 2, 0).ok());
  EXPECT_EQ(pool_nice_values(pool, 16), std::set<int>{base});
}

TEST(ThreadPriority, AnIncrementOutsideItsRangeIsRefused) {
  boost::asio::thread_pool pool(1);
  for (int bad : {-1, kMaxWorkerNice + 1}) {
    const Status s = lower_pool_priority(pool, 1, bad);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(s.error().message.find(std::to_string(bad)), std::string::npos) << s.error().message;
  }
  pool.join();
}

TEST(ThreadPriority, APoolWithFewerThreadsThanSaidIsReportedNotHung) {
  boost::asio::thread_pool pool(1);
  const Status s = lower_pool_priority(pool, 2, 1, std::chrono::milliseconds(200));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("only 1 of 2"), std::string::npos) << s.error().message;
  pool.join();
}

}  // namespace
}  // namespace vlp::server
