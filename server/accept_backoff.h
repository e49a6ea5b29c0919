#pragma once
// What a listener does when accept() fails, shared by every listener (robots,
// metrics): out of descriptors or memory (EMFILE, ENFILE, ENOBUFS, ENOMEM) it
// waits before it tries again, kFirstAcceptBackoff growing to
// kMaxAcceptBackoff, and logs once per episode (its first failure, and how
// many there were when accepting works again), not once per attempt. An
// error that concerns only the connection being accepted (the peer reset
// it while it waited in the backlog) is retried at once.
//
// Why: at the descriptor limit the pending connection stays in the backlog,
// so accept fails again at once; without a pause one /metrics connection
// spun a core at 100 % and wrote ~10 MB/s of log.
//
// Thread safety: none; one per accept loop.

#include <chrono>
#include <cstdint>
#include <string>

#include <boost/system/error_code.hpp>

namespace vlp::server {

inline constexpr std::chrono::milliseconds kFirstAcceptBackoff{100};
inline constexpr std::chrono::milliseconds kMaxAcceptBackoff{1000};

// True for the errors that say the process or system is out of a resource.
bool is_resource_exhaustion(const boost::system::error_code& ec);

class AcceptBackoff {
 public:
  explicit AcceptBackoff(std::string listener) : listener_(std::move(listener)) {}

  // accept() failed with `ec`: how long to wait before the next (0: at once).
  std::chrono::milliseconds failed(const boost::system::error_code& ec);
  // accept() worked: ends an episode (and logs its end).
  void succeeded();

  bool in_episode() const { return failures_ > 0; }
  std::uint64_t failures() const { return failures_; }

 private:
  std::string listener_;
  std::chrono::milliseconds next_{kFirstAcceptBackoff};
  std::uint64_t failures_ = 0;  // in the current episode
  std::chrono::steady_clock::time_point episode_started_;
};

}  // namespace vlp::server
