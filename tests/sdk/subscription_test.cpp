#include "sdk/src/callback_list.h"

#include <atomic>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

namespace vlp::sdk::internal {
namespace {

TEST(Subscription, CallbackRunsWhileTheHandleLives) {
  auto list = CallbackList<int>::create();
  int sum = 0;
  {
    Subscription sub = list->subscribe([&](const int& v) { sum += v; });
    EXPECT_TRUE(sub.active());
    list->call(2);
    list->call(3);
  }  // destroyed: unsubscribed
  list->call(100);
  EXPECT_EQ(sum, 5);
  EXPECT_EQ(list->size(), 0u);
}

TEST(Subscription, ResetUnsubscribesAndIsIdempotent) {
  auto list = CallbackList<int>::create();
  int calls = 0;
  Subscription sub = list->subscribe([&](const int&) { ++calls; });
  sub.reset();
  sub.reset();
  EXPECT_FALSE(sub.active());
  list->call(1);
  EXPECT_EQ(calls, 0);
}

TEST(Subscription, MovingTransfersOwnership) {
  auto list = CallbackList<int>::create();
  int calls = 0;
  Subscription outer;
  {
    Subscription inner = list->subscribe([&](const int&) { ++calls; });
    outer = std::move(inner);
  }  // the moved-from handle unsubscribes nothing
  list->call(1);
  EXPECT_EQ(calls, 1);
  outer = Subscription();  // assigning over it unsubscribes
  list->call(1);
  EXPECT_EQ(calls, 1);
}

TEST(Subscription, HandleMayOutliveTheList) {
  auto list = CallbackList<int>::create();
  Subscription sub = list->subscribe([](const int&) {});
  list.reset();
  sub.reset();  // no crash, no effect
  EXPECT_FALSE(sub.active());
}

TEST(Subscription, ReleasesTheCapturedStateOnReset) {
  auto list = CallbackList<int>::create();
  auto token = std::make_shared<int>(0);
  std::weak_ptr<int> weak = token;
  Subscription sub = list->subscribe([token](const int&) {});
  token.reset();
  EXPECT_FALSE(weak.expired());
  sub.reset();
  EXPECT_TRUE(weak.expired());
}

TEST(Subscription, ResetFromInsideTheCallbackDoesNotDeadlock) {
  auto list = CallbackList<int>::create();
  int calls = 0;
  Subscription sub;
  sub = list->subscribe([&](const int&) {
    ++calls;
    sub.reset();
  });
  list->call(1);
  list->call(1);
  EXPECT_EQ(calls, 1);
}

TEST(Subscription, OthersStillCalledWhenOneUnsubscribes) {
  auto list = CallbackList<int>::create();
  int a = 0, b = 0;
  Subscription sa = list->subscribe([&](const int&) { ++a; });
  Subscription sb = list->subscribe([&](const int&) { ++b; });
  sa.reset();
  list->call(1);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 1);
}

TEST(Subscription, ResetWaitsForARunningCallback) {
  // After reset() returns on another thread, the callback is not running.
  auto list = CallbackList<int>::create();
  std::atomic<bool> inside{false}, release{false}, finished{false};
  Subscription sub = list->subscribe([&](const int&) {
    inside = true;
    while (!release) std::this_thread::yield();
    finished = true;
  });
  std::thread caller([&] { list->call(1); });
  while (!inside) std::this_thread::yield();
  std::thread releaser([&] { release = true; });
  sub.reset();
  EXPECT_TRUE(finished.load());
  caller.join();
  releaser.join();
}

TEST(Subscription, ThrowingCallbackDoesNotEscape) {
  auto list = CallbackList<int>::create();
  int after = 0;
  Subscription a = list->subscribe([](const int&) { throw 1; });
  Subscription b = list->subscribe([&](const int&) { ++after; });
  EXPECT_NO_THROW(list->call(1));
  EXPECT_EQ(after, 1);
}

TEST(Subscription, EmptyCallbackIsRefused) {
  auto list = CallbackList<int>::create();
  Subscription sub = list->subscribe(nullptr);
  EXPECT_FALSE(sub.active());
  EXPECT_EQ(list->size(), 0u);
}

TEST(Subscription, SubscribersAreBounded) {
  auto list = CallbackList<int>::create();
  std::vector<Subscription> subs;
  for (std::size_t i = 0; i < kMaxSubscribers; ++i) subs.push_back(list->subscribe([](const int&) {}));
  EXPECT_FALSE(list->subscribe([](const int&) {}).active());
}

}  // namespace
}  // namespace vlp::sdk::internal
