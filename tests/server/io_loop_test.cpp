// run_io_loop against io_context::run(): the same handlers run, a quiet
// loop wakes at once for the first event, a busy one batches, and both
// return when the context runs out of work or is stopped.
#include "server/io_loop.h"

#include <atomic>
#include <chrono>
#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <gtest/gtest.h>

namespace vlp::server {
namespace {

using namespace std::chrono_literals;
namespace asio = boost::asio;

TEST(IoLoop, RunsEveryHandlerAndReturnsWhenOutOfWork) {
  for (const auto window : {0us, 1000us}) {
    asio::io_context io;
    int ran = 0;
    // Handlers that post more handlers, and a timer: all run, then it returns.
    for (int i = 0; i < 10; ++i) {
      asio::post(io, [&] {
        ++ran;
        asio::post(io, [&] { ++ran; });
      });
    }
    asio::steady_timer timer(io, 5ms);
    timer.async_wait([&](const boost::system::error_code&) { ++ran; });
    run_io_loop(io, window);
    EXPECT_EQ(ran, 21) << "window " << window.count() << " us";
  }
}

TEST(IoLoop, AQuietLoopWakesAtOnceAndStopEndsIt) {
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  std::thread runner([&] { run_io_loop(io, 10'000us); });
  // Quiet for a while: the first event is not held back by the window.
  std::this_thread::sleep_for(50ms);
  std::atomic<std::int64_t> waited_us{-1};
  const auto posted = std::chrono::steady_clock::now();
  asio::post(io, [&] {
    waited_us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - posted).count();
  });
  while (waited_us < 0) std::this_thread::sleep_for(1ms);
  // Well under the 10 ms window (generous for a loaded or sanitized build).
  EXPECT_LT(waited_us.load(), 8'000);
  io.stop();
  runner.join();
  EXPECT_TRUE(io.stopped());
}

TEST(IoLoop, AWindowOverTheCeilingIsClamped) {
  asio::io_context io;
  auto work = asio::make_work_guard(io);
  std::atomic<int> ran{0};
  std::thread runner([&] { run_io_loop(io, std::chrono::microseconds(3'600'000'000LL)); });
  // Two events in a row: the second waits out the (clamped) window, not an hour.
  asio::post(io, [&] { ++ran; });
  while (ran < 1) std::this_thread::sleep_for(1ms);
  asio::post(io, [&] { ++ran; });
  const auto start = std::chrono::steady_clock::now();
  while (ran < 2 && std::chrono::steady_clock::now() - start < 5s) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(ran.load(), 2);
  io.stop();
  runner.join();
}

}  // namespace
}  // namespace vlp::server
