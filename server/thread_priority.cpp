#include "server/thread_priority.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>

#include <boost/asio/post.hpp>

namespace vlp::server {
namespace {

id_t thread_id() { return static_cast<id_t>(::syscall(SYS_gettid)); }

// Every thread of the pool holds its task until all have one: so that each
// of them runs exactly one (a free thread would otherwise take two).
struct Rendezvous {
  std::mutex mutex;
  std::condition_variable changed;
  std::size_t arrived = 0;
  std::size_t failed_errno = 0;
  bool released = false;
};

}  // namespace

int current_thread_nice() {
  errno = 0;
  return ::getpriority(PRIO_PROCESS, thread_id());
}

Status lower_pool_priority(boost::asio::thread_pool& pool, std::size_t threads, int nice_increment,
                           std::chrono::milliseconds wait) {
  if (nice_increment < 0 || nice_increment > kMaxWorkerNice) {
    return make_error(ErrorCode::kInvalidArgument,
                      "worker nice " + std::to_string(nice_increment) + " is outside 0.." +
                          std::to_string(kMaxWorkerNice));
  }
  if (nice_increment == 0 || threads == 0) return Status::Ok();
  auto meeting = std::make_shared<Rendezvous>();
  for (std::size_t i = 0; i < threads; ++i) {
    boost::asio::post(pool, [meeting, threads, nice_increment] {
      const int target = std::min(current_thread_nice() + nice_increment, kMaxWorkerNice);
      const int result = ::setpriority(PRIO_PROCESS, thread_id(), target);
      std::unique_lock lock(meeting->mutex);
      if (result != 0 && meeting->failed_errno == 0) meeting->failed_errno = static_cast<std::size_t>(errno);
      ++meeting->arrived;
      meeting->changed.notify_all();
      meeting->changed.wait(lock, [&] { return meeting->released || meeting->arrived == threads; });
    });
  }
  std::unique_lock lock(meeting->mutex);
  const bool all = meeting->changed.wait_for(lock, wait, [&] { return meeting->arrived == threads; });
  meeting->released = true;  // lets the threads go even if some never came
  meeting->changed.notify_all();
  if (!all) {
    return make_error(ErrorCode::kInternal, "only " + std::to_string(meeting->arrived) + " of " +
                                               std::to_string(threads) + " worker threads took their priority");
  }
  if (meeting->failed_errno != 0) {
    return make_error(ErrorCode::kIoError, std::string("cannot lower the workers' priority: ") +
                                               std::strerror(static_cast<int>(meeting->failed_errno)));
  }
  return Status::Ok();
}

}  // namespace vlp::server
