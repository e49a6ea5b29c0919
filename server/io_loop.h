#pragma once
// How the server's I/O thread runs its io_context. With a batch window of
// 0 it is io_context::run(): every robot's write wakes the thread. With a
// window, the thread still wakes at once for the first event after a quiet
// spell, but after each pass that found work it sleeps the window before
// it looks again, so one epoll_wait collects the writes of many robots.
//
// Why: at 300 robots the thread was woken ~11,000 times a second, each a
// context switch here and, for the robot's side of a loopback connection,
// a wake-up IPI; on a virtual machine both cost microseconds. A 1 ms
// window cut the server's and load generator's CPU together by ~15 % (docs/
// benchmarks.md) for ~1 ms more median latency, which is small against the
// frame's own age when it arrives (readout alone is ~30 ms).
//
// Returns when the io_context runs out of work or is stopped.

#include <chrono>

#include <boost/asio/io_context.hpp>

namespace vlp::server {

// Longer windows save little more and add their length to every answer.
inline constexpr std::chrono::microseconds kMaxIoBatchWindow{10'000};

void run_io_loop(boost::asio::io_context& io, std::chrono::microseconds batch_window);

}  // namespace vlp::server
