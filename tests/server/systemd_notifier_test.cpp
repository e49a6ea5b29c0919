// vlp-server's messages to systemd (server/systemd_notifier.h), received on
// a socket the test binds as NOTIFY_SOCKET.
#include "server/systemd_notifier.h"

#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "tests/server/notify_socket.h"

namespace vlp::server {
namespace {

using namespace std::chrono_literals;
using testing::NotifySocket;

class SystemdNotifierTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(socket_.bound()) << socket_.path();
    ::setenv("NOTIFY_SOCKET", socket_.path().c_str(), 1);
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
  void TearDown() override {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
  NotifySocket socket_;
};

TEST_F(SystemdNotifierTest, OutsideSystemdItIsOffAndSendsNothing) {
  ::unsetenv("NOTIFY_SOCKET");
  SystemdNotifier notifier = SystemdNotifier::from_environment();
  EXPECT_FALSE(notifier.enabled());
  const SupervisorHooks hooks = notifier.hooks();
  EXPECT_EQ(hooks.heartbeat_interval.count(), 0);
  EXPECT_FALSE(hooks.heartbeat);
  EXPECT_FALSE(hooks.stopping);
  notifier.ready("listening on 127.0.0.1:1");
  notifier.stopping(0);
  EXPECT_FALSE(socket_.receive(100ms));
}

TEST_F(SystemdNotifierTest, ReadyStatusAndStopping) {
  SystemdNotifier notifier = SystemdNotifier::from_environment();
  ASSERT_TRUE(notifier.enabled());
  EXPECT_FALSE(notifier.watchdog_enabled());
  // Without a watchdog the heartbeat only refreshes the status line.
  SupervisorHooks hooks = notifier.hooks();
  EXPECT_EQ(hooks.heartbeat_interval, kStatusRefreshInterval);

  notifier.ready("listening on 0.0.0.0:7700");
  EXPECT_EQ(socket_.receive(1s), "READY=1\nSTATUS=listening on 0.0.0.0:7700");
  hooks.heartbeat(3);
  EXPECT_EQ(socket_.receive(1s), "STATUS=listening on 0.0.0.0:7700; 3 sessions open");
  hooks.stopping(2);
  EXPECT_EQ(socket_.receive(1s), "STOPPING=1\nSTATUS=shutting down: 2 sessions open");
  // No "listening" status over the shutdown's.
  hooks.heartbeat(1);
  EXPECT_FALSE(socket_.receive(100ms));
}

TEST_F(SystemdNotifierTest, WatchdogPingsAtHalfTheInterval) {
  ::setenv("WATCHDOG_USEC", "400000", 1);
  SystemdNotifier notifier = SystemdNotifier::from_environment();
  ASSERT_TRUE(notifier.watchdog_enabled());
  EXPECT_EQ(notifier.watchdog_ping_interval(), 200ms);
  EXPECT_EQ(notifier.hooks().heartbeat_interval, 200ms);
  // Before READY the ping goes alone; after it, with the status.
  notifier.heartbeat(0);
  EXPECT_EQ(socket_.receive(1s), "WATCHDOG=1");
  notifier.ready("listening on 127.0.0.1:9");
  ASSERT_TRUE(socket_.receive(1s));
  notifier.heartbeat(4);
  EXPECT_EQ(socket_.receive(1s), "WATCHDOG=1\nSTATUS=listening on 127.0.0.1:9; 4 sessions open");
  // Pings go on after STOPPING=1 (systemd no longer needs them then).
  notifier.stopping(0);
  ASSERT_TRUE(socket_.receive(1s));
  notifier.heartbeat(0);
  EXPECT_EQ(socket_.receive(1s), "WATCHDOG=1");
}

TEST_F(SystemdNotifierTest, AWatchdogMeantForAnotherProcessIsIgnored) {
  ::setenv("WATCHDOG_USEC", "400000", 1);
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  EXPECT_FALSE(SystemdNotifier::from_environment().watchdog_enabled());
  ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  EXPECT_TRUE(SystemdNotifier::from_environment().watchdog_enabled());
}

TEST_F(SystemdNotifierTest, ATinyWatchdogIntervalIsClamped) {
  ::setenv("WATCHDOG_USEC", "1", 1);
  EXPECT_EQ(SystemdNotifier::from_environment().watchdog_ping_interval(), kMinWatchdogPingInterval);
}

TEST(StatusValue, IsOneBoundedLine) {
  EXPECT_EQ(status_value("a\nb\rc"), "a b c");
  EXPECT_EQ(status_value(std::string(2 * kMaxStatusBytes, 'x')).size(), kMaxStatusBytes);
}

}  // namespace
}  // namespace vlp::server
