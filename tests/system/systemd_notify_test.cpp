// The real vlp-server under a stand-in for systemd: NOTIFY_SOCKET names a
// socket the test binds, WATCHDOG_USEC asks for pings. READY=1 must come
// once the port is bound, WATCHDOG=1 at half the interval while the server
// runs, STOPPING=1 when SIGTERM starts the shutdown (server/
// systemd_notifier.h, deploy/vlp-server.service).
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/admin/admin_processes.h"
#include "tests/server/notify_socket.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
using admin::testing::ServerProcess;
using admin::testing::TempDir;
using server::testing::NotifySocket;

// Random enough for any token check the server makes.
constexpr const char* kToken = "Qm7v2XkPz9Lr4TgW8cYb1NsH";

// Reads every datagram as it comes, as systemd does: an unread socket
// fills up and would block the server's sd_notify.
class Collector {
 public:
  Collector() : reader_([this] { run(); }) {}
  ~Collector() {
    done_ = true;
    reader_.join();
  }
  const NotifySocket& socket() const { return socket_; }

  std::vector<std::string> messages() const {
    const std::lock_guard lock(mutex_);
    return messages_;
  }
  // Index of the first message from `from` on that contains `needle`, or -1
  // once `timeout` has passed.
  int wait_for(const std::string& needle, std::chrono::milliseconds timeout, std::size_t from = 0) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const std::vector<std::string> seen = messages();
      for (std::size_t i = from; i < seen.size(); ++i) {
        if (seen[i].find(needle) != std::string::npos) return static_cast<int>(i);
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
  std::size_t count(const std::string& needle) const {
    std::size_t n = 0;
    for (const std::string& m : messages()) n += m.find(needle) != std::string::npos ? 1 : 0;
    return n;
  }
  std::string dump() const {
    std::string out;
    for (const std::string& m : messages()) out += "[" + m + "] ";
    return out;
  }

 private:
  void run() {
    while (!done_) {
      std::optional<std::string> m = socket_.receive(50ms);
      if (!m) continue;
      const std::lock_guard lock(mutex_);
      messages_.push_back(std::move(*m));
    }
  }

  NotifySocket socket_;
  std::atomic<bool> done_{false};
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
  std::thread reader_;  // last: starts once the rest is constructed
};

// The environment the next child inherits, restored afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~ScopedEnv() { ::unsetenv(name_); }

 private:
  const char* name_;
};

// vlp-server started as systemd starts a Type=notify unit: NOTIFY_SOCKET
// set to the collector's socket and, unless empty, WATCHDOG_USEC.
std::unique_ptr<ServerProcess> start_notifying(const TempDir& dir, const Collector& systemd,
                                               const std::string& watchdog_usec) {
  ScopedEnv socket("NOTIFY_SOCKET", systemd.socket().path().string());
  std::optional<ScopedEnv> watchdog;
  if (!watchdog_usec.empty()) watchdog.emplace("WATCHDOG_USEC", watchdog_usec);
  return std::make_unique<ServerProcess>(dir.path(), kToken, std::vector<std::string>{"--http-port", "0"});
}

TEST(SystemdNotify, ReadyOnceListeningThenWatchdogPingsThenStopping) {
  TempDir dir("vlp-notify-test-");
  Collector systemd;
  ASSERT_TRUE(systemd.socket().bound());
  const auto server = start_notifying(dir, systemd, "200000");  // pings every 100 ms
  ASSERT_GT(server->port(), 0);

  const int ready = systemd.wait_for("READY=1", 10s);
  ASSERT_GE(ready, 0) << systemd.dump();
  const std::string ready_message = systemd.messages()[static_cast<std::size_t>(ready)];
  EXPECT_NE(ready_message.find("STATUS=listening on 127.0.0.1:" + std::to_string(server->port())), std::string::npos)
      << ready_message;
  EXPECT_NE(ready_message.find(", http on 127.0.0.1:"), std::string::npos) << ready_message;
  EXPECT_EQ(systemd.count("STOPPING=1"), 0u);

  // ~10 pings a second; 1.5 s gives a slow machine room to spare.
  const std::size_t before = systemd.count("WATCHDOG=1");
  std::this_thread::sleep_for(1500ms);
  const std::size_t pings = systemd.count("WATCHDOG=1") - before;
  EXPECT_GE(pings, 5u) << systemd.dump();
  EXPECT_LE(pings, 20u) << systemd.dump();
  EXPECT_GE(systemd.wait_for("sessions open", 1s, static_cast<std::size_t>(ready)), 0) << systemd.dump();

  server->stop();  // SIGTERM, waits for the exit
  EXPECT_GE(systemd.wait_for("STOPPING=1", 2s, static_cast<std::size_t>(ready)), 0) << systemd.dump();
  EXPECT_GE(systemd.wait_for("STATUS=shutting down", 2s, static_cast<std::size_t>(ready)), 0) << systemd.dump();
}

TEST(SystemdNotify, NoWatchdogAskedNoPings) {
  TempDir dir("vlp-notify-test-");
  Collector systemd;
  ASSERT_TRUE(systemd.socket().bound());
  const auto server = start_notifying(dir, systemd, "");
  ASSERT_GT(server->port(), 0);
  ASSERT_GE(systemd.wait_for("READY=1", 10s), 0) << systemd.dump();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(systemd.count("WATCHDOG=1"), 0u) << systemd.dump();
  server->stop();
  EXPECT_GE(systemd.wait_for("STOPPING=1", 2s), 0) << systemd.dump();
}

}  // namespace
}  // namespace vlp
