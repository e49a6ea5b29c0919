#pragma once
// What a Server tells whoever supervises its process (vlp-server's main
// binds these to systemd: server/systemd_notifier.h). The Server calls the
// hooks; it knows nothing of systemd.
//
// Thread safety: heartbeat is called from the server's I/O thread, stopping
// from the thread that starts the shutdown; a hook must be safe to call
// from there.

#include <chrono>
#include <cstddef>
#include <functional>

namespace vlp::server {

struct SupervisorHooks {
  // Every heartbeat_interval (0: never), by a timer on the I/O loop: every
  // robot's reads and writes run on that loop, so a loop too busy or stuck
  // to run the timer misses its heartbeats, which is what a watchdog must
  // see. Given the number of open sessions, for a status line.
  std::chrono::microseconds heartbeat_interval{0};
  std::function<void(std::size_t sessions_open)> heartbeat;
  // Once, as the shutdown begins (request_stop, SIGINT, SIGTERM).
  std::function<void(std::size_t sessions_open)> stopping;
};

}  // namespace vlp::server
