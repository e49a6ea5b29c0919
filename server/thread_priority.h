#pragma once
// The worker pools run at a lower CPU priority than the I/O thread.
//
// Why: when frames arrive faster than the workers can solve them, the
// cores are busy with solving. At equal priority the I/O thread gets only
// its share of them, so robots' bytes wait in the kernel's socket buffers,
// where nothing is dropped and every frame grows old (seen: answers 1.5 s
// late, 0.2 s of it in the server). Reading, dropping the oldest frame of a
// robot's queue (frames_in_flight.h) and writing answers cost a fraction
// of solving; with the I/O thread first, the server reads every frame when
// it comes, sheds what it cannot solve where it is cheapest, and the
// frames it solves are the newest.
//
// Linux schedules threads as tasks, so a thread's nice value is its own
// (setpriority on its thread id); raising it needs no privilege.
//
// Thread safety: call once per pool, before it takes work.

#include <chrono>
#include <cstddef>

#include <boost/asio/thread_pool.hpp>

#include "core/expected.h"

namespace vlp::server {

inline constexpr int kMaxWorkerNice = 19;

// Adds `nice_increment` (0..kMaxWorkerNice) to the nice value of each of the
// `threads` threads of `pool` (exactly as many as the pool was made with).
// kIoError naming the errno if a thread's priority cannot be set;
// kInternal if the pool's threads do not all take their task within `wait`.
Status lower_pool_priority(boost::asio::thread_pool& pool, std::size_t threads, int nice_increment,
                           std::chrono::milliseconds wait = std::chrono::seconds(5));

// The calling thread's nice value (for tests and the start-up log).
int current_thread_nice();

}  // namespace vlp::server
