#pragma once
// vlp-server's messages to systemd (sd_notify(3)) for a Type=notify unit
// (deploy/vlp-server.service):
//   READY=1     once the listeners are bound and the map store is open;
//   STATUS=     where it listens and how many sessions are open;
//   STOPPING=1  as the graceful shutdown begins;
//   WATCHDOG=1  at half the unit's WatchdogSec= (sd_watchdog_enabled(3)),
//               from the Server's heartbeat: a timer on its I/O loop.
//
// Why: a Type=simple unit counts as started at fork, before the store is
// open or the port bound, so units ordered after it started too early and
// a server that failed to bind looked started; and a server whose I/O loop
// is stuck held every robot's connection without answering until someone
// noticed. With the watchdog, systemd kills and restarts it instead.
//
// Not under systemd (no NOTIFY_SOCKET), enabled() is false and every call
// does nothing.
//
// Thread safety: every member may be called from any thread.

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>

#include "server/supervisor_hooks.h"

namespace vlp::server {

// The status line is refreshed this often when systemd asks for no watchdog.
inline constexpr std::chrono::microseconds kStatusRefreshInterval = std::chrono::seconds(5);
// A WatchdogSec= too small to ping at half of is pinged this often instead
// (a zero interval would spin the I/O loop).
inline constexpr std::chrono::microseconds kMinWatchdogPingInterval = std::chrono::milliseconds(1);

class SystemdNotifier {
 public:
  // Reads NOTIFY_SOCKET, and WATCHDOG_USEC / WATCHDOG_PID through
  // sd_watchdog_enabled (a watchdog meant for another process is ignored).
  // Returned as a prvalue: the object is neither copied nor moved (its
  // hooks point at it).
  static SystemdNotifier from_environment();

  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  bool enabled() const { return enabled_; }
  bool watchdog_enabled() const { return watchdog_ping_interval_.count() > 0; }
  // Half of WatchdogSec= (at least kMinWatchdogPingInterval); 0 without a watchdog.
  std::chrono::microseconds watchdog_ping_interval() const { return watchdog_ping_interval_; }

  // READY=1 with STATUS=<listening>; later status lines start with it.
  void ready(std::string_view listening);
  // WATCHDOG=1 (with a watchdog) and the status line.
  void heartbeat(std::size_t sessions_open);
  // STOPPING=1 and a status line saying so.
  void stopping(std::size_t sessions_open);

  // heartbeat and stopping bound to this object, which must outlive the
  // Server they are given to. No hooks (interval 0) when not enabled().
  SupervisorHooks hooks();

 private:
  SystemdNotifier(bool enabled, std::chrono::microseconds watchdog_ping_interval);
  void send(const std::string& message) const;

  bool enabled_ = false;
  std::chrono::microseconds watchdog_ping_interval_{0};
  mutable std::mutex mutex_;
  std::string listening_;  // guarded by mutex_
  bool stopping_ = false;  // guarded by mutex_: no "running" status after STOPPING=1
};

// A status value as sd_notify needs it: one line (newlines would start a
// new assignment), at most kMaxStatusBytes.
inline constexpr std::size_t kMaxStatusBytes = 512;
std::string status_value(std::string_view text);

}  // namespace vlp::server
