#pragma once
// A gate for system tests that hold a server thread inside a hook
// (ServerHooks::before_survey_solve) and need to know that it is held.
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace vlp::testing {

// Lets the test hold the solver and see that it is held.
class Gate {
 public:
  void arrive_and_wait(std::chrono::seconds longest) {
    std::unique_lock lock(mutex_);
    arrived_ = true;
    changed_.notify_all();
    changed_.wait_for(lock, longest, [this] { return open_; });
  }
  bool wait_arrived(std::chrono::seconds longest) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, longest, [this] { return arrived_; });
  }
  void open() {
    std::lock_guard lock(mutex_);
    open_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  bool arrived_ = false;
  bool open_ = false;
};

}  // namespace vlp::testing
