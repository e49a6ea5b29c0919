#include "server/systemd_notifier.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

namespace vlp::server {

SystemdNotifier SystemdNotifier::from_environment() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  if (socket == nullptr || *socket == '\0') return SystemdNotifier(false, std::chrono::microseconds(0));
  std::uint64_t usec = 0;
  // 0: leave the variables set (nothing here starts children that could
  // mistake them for their own; WATCHDOG_PID would tell them apart anyway).
  const int watchdog = sd_watchdog_enabled(0, &usec);
  if (watchdog < 0) spdlog::warn("systemd watchdog settings unreadable (WATCHDOG_USEC, WATCHDOG_PID); no watchdog");
  std::chrono::microseconds ping{0};
  if (watchdog > 0 && usec > 0) ping = std::max(std::chrono::microseconds(usec / 2), kMinWatchdogPingInterval);
  return SystemdNotifier(true, ping);
}

SystemdNotifier::SystemdNotifier(bool enabled, std::chrono::microseconds watchdog_ping_interval)
    : enabled_(enabled), watchdog_ping_interval_(watchdog_ping_interval) {}

void SystemdNotifier::send(const std::string& message) const {
  if (!enabled_) return;
  // A lost notification is not worth stopping for: systemd then times out
  // the start or the watchdog, which reports the problem where it shows.
  if (const int r = sd_notify(0, message.c_str()); r < 0) {
    spdlog::warn("sd_notify to NOTIFY_SOCKET failed (errno {})", -r);
  }
}

void SystemdNotifier::ready(std::string_view listening) {
  std::string message;
  {
    const std::lock_guard lock(mutex_);
    listening_ = status_value(listening);
    message = "READY=1\nSTATUS=" + listening_;
  }
  send(message);
}

void SystemdNotifier::heartbeat(std::size_t sessions_open) {
  std::string message = watchdog_enabled() ? "WATCHDOG=1" : "";
  {
    const std::lock_guard lock(mutex_);
    if (!stopping_ && !listening_.empty()) {
      if (!message.empty()) message += '\n';
      message += "STATUS=" + status_value(listening_ + "; " + std::to_string(sessions_open) + " sessions open");
    }
  }
  if (!message.empty()) send(message);
}

void SystemdNotifier::stopping(std::size_t sessions_open) {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  send("STOPPING=1\nSTATUS=" + status_value("shutting down: " + std::to_string(sessions_open) + " sessions open"));
}

SupervisorHooks SystemdNotifier::hooks() {
  SupervisorHooks hooks;
  if (!enabled_) return hooks;
  hooks.heartbeat_interval = watchdog_enabled() ? watchdog_ping_interval_ : kStatusRefreshInterval;
  hooks.heartbeat = [this](std::size_t sessions_open) { heartbeat(sessions_open); };
  hooks.stopping = [this](std::size_t sessions_open) { stopping(sessions_open); };
  return hooks;
}

std::string status_value(std::string_view text) {
  std::string out(text.substr(0, kMaxStatusBytes));
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

}  // namespace vlp::server
