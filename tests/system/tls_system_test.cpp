// vlp-server's TLS listener over loopback (transport/, docs/server.md
// "TLS"): what a robot, vlp-admin or a stranger meets before any credential.
// The SDK names a wrong CA and a wrong server name as kCertificateRejected
// and a plain-TCP server as kTlsFailed; the server closes garbage, plain
// TCP and a handshake that never starts (at the handshake deadline), and
// refuses a client without the certificate it requires, while a good
// client is served throughout. Certificates: tests/system/test_tls.h.

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <vlp/client.h>

#include "server/server.h"
#include "server/store_map_source.h"
#include "storage/map_store.h"
#include "tests/system/raw_client.h"
#include "tests/system/test_tls.h"

namespace vlp {
namespace {

using namespace std::chrono_literals;
using proto::MessageType;
using testing::RawClient;
using testing::RawClientOptions;
using testing::test_certificate;
using testing::tls_client;

class TlsSystemTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (server_) {
      server_->request_stop();
      server_->wait();
    }
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  void start(const std::function<void(server::ServerConfig&)>& adjust = {}) {
    dir_ = std::filesystem::temp_directory_path() /
           ("vlp-tls-system-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    auto store = storage::MapStore::open(dir_ / "maps.db");
    ASSERT_TRUE(store.ok()) << store.error().message;
    server::ServerConfig config;
    config.listen_address = "127.0.0.1";
    config.port = 0;
    config.data_dir = dir_.string();
    config.admin_token = "tls-system-test-bootstrap-admin";
    config.worker_threads = 1;
    config.log_level = "warn";
    testing::use_test_tls(config);
    if (adjust) adjust(config);
    server_ = std::make_unique<server::Server>(
        config, std::make_shared<server::StoreMapSource>(std::shared_ptr<storage::MapStore>(std::move(*store))));
    const Status started = server_->start();
    ASSERT_TRUE(started.ok()) << started.error().message;
  }

  std::uint16_t port() const { return server_->port(); }

  // A Ping before the handshake is answered with a Pong: the connection
  // works end to end without a credential.
  static ::testing::AssertionResult pongs(RawClient& client) {
    if (!client.connected()) return ::testing::AssertionFailure() << "not connected: " << client.handshake_error().message();
    v1::Ping ping;
    ping.set_nonce(7);
    if (!client.send(MessageType::kPing, ping)) return ::testing::AssertionFailure() << "Ping not sent";
    const auto r = client.read(5s);
    if (!r || r->type != MessageType::kPong) return ::testing::AssertionFailure() << "got " << testing::describe(r);
    return ::testing::AssertionSuccess();
  }

  // The SDK's first failed attempt against this server with `tls`.
  sdk::ConnectionStatus first_failure(const sdk::TlsOptions& tls) {
    sdk::ClientConfig config;
    config.endpoints = {"127.0.0.1:" + std::to_string(port())};
    config.tls = tls;
    config.robot_id = "tls-robot";
    config.building = "lab";
    config.credentials = "vlp1.0000000000000000.none";
    config.camera = {640, 480, 600.0, 600.0, 319.5, 239.5, {}, 2e-5, 5e-5};
    config.connect_timeout = 3s;
    sdk::Client client(config);
    std::mutex mutex;
    std::condition_variable changed;
    std::optional<sdk::ConnectionStatus> failed;
    sdk::Subscription sub = client.subscribe_connection_state([&](const sdk::ConnectionStatus& s) {
      std::lock_guard lock(mutex);
      if (!failed && s.last_error != sdk::Result::kOk) failed = s;
      changed.notify_all();
    });
    EXPECT_EQ(client.start(), sdk::Result::kOk) << client.connection_status().message;
    std::unique_lock lock(mutex);
    changed.wait_for(lock, 10s, [&] { return failed.has_value(); });
    lock.unlock();
    client.stop();
    return failed.value_or(sdk::ConnectionStatus{});
  }

  std::filesystem::path dir_;
  std::unique_ptr<server::Server> server_;
};

TEST_F(TlsSystemTest, ARawClientThatTrustsTheCaIsServedOverTls13) {
  start();
  RawClient client(port(), tls_client());
  ASSERT_TRUE(client.connected()) << client.handshake_error().message();
  EXPECT_NE(client.transport().describe().find("TLSv1.3"), std::string::npos) << client.transport().describe();
  EXPECT_TRUE(pongs(client));
}

TEST_F(TlsSystemTest, TheSdkNamesAServerCertificateFromAnotherCaAsRejected) {
  start();
  sdk::TlsOptions tls;
  tls.ca_file = test_certificate("other-ca.pem");
  const sdk::ConnectionStatus s = first_failure(tls);
  EXPECT_EQ(s.last_error, sdk::Result::kCertificateRejected) << sdk::to_string(s.last_error) << ": " << s.message;
  EXPECT_NE(s.message.find("the server's certificate was rejected"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("issuer"), std::string::npos) << s.message;  // "unable to get local issuer certificate"
}

TEST_F(TlsSystemTest, TheSdkNamesACertificateForAnotherNameAsRejected) {
  start();
  sdk::TlsOptions tls;
  tls.ca_file = test_certificate("ca.pem");
  tls.server_name = "positioning.example.org";
  const sdk::ConnectionStatus s = first_failure(tls);
  EXPECT_EQ(s.last_error, sdk::Result::kCertificateRejected) << sdk::to_string(s.last_error) << ": " << s.message;
  EXPECT_NE(s.message.find("mismatch"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("positioning.example.org"), std::string::npos) << s.message;
}

TEST_F(TlsSystemTest, TheSdkNamesAPlainTcpServerAsTlsFailed) {
  start([](server::ServerConfig& c) {
    c.transport = transport::Kind::kPlain;
    c.tls = {};
  });
  sdk::TlsOptions tls;
  tls.ca_file = test_certificate("ca.pem");
  const sdk::ConnectionStatus s = first_failure(tls);
  EXPECT_EQ(s.last_error, sdk::Result::kTlsFailed) << sdk::to_string(s.last_error) << ": " << s.message;
  EXPECT_NE(s.message.find("plain-TCP server"), std::string::npos) << s.message;
}

TEST_F(TlsSystemTest, GarbageInsteadOfAClientHelloIsClosedAtOnce) {
  start();
  RawClient garbage(port());  // plain TCP: the bytes go as they are
  ASSERT_TRUE(garbage.connected());
  const auto sent_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(garbage.send_bytes(std::vector<std::uint8_t>(300, 0x5a)));
  EXPECT_TRUE(garbage.wait_closed(2s));
  EXPECT_LT(std::chrono::steady_clock::now() - sent_at, 2s);
  RawClient good(port(), tls_client());
  EXPECT_TRUE(pongs(good));
  EXPECT_GE(server_->context().metrics.tls_handshake_failures.load(), 1u);
}

TEST_F(TlsSystemTest, AConnectionThatNeverStartsTheHandshakeIsClosedAtTheHandshakeDeadline) {
  start([](server::ServerConfig& c) { c.handshake_timeout_ms = 600; });
  const auto connected_at = std::chrono::steady_clock::now();
  RawClient silent(port());  // TCP only; no ClientHello ever
  ASSERT_TRUE(silent.connected());
  RawClient good(port(), tls_client());
  EXPECT_TRUE(pongs(good));
  EXPECT_TRUE(silent.wait_closed(5s));
  const auto held = std::chrono::steady_clock::now() - connected_at;
  EXPECT_GE(held, 500ms);  // not before the deadline...
  EXPECT_LT(held, 3s);     // ...and not long after it
}

TEST_F(TlsSystemTest, APlainClientIsClosedQuicklyWhileATlsRobotIsServed) {
  start();
  RawClient good(port(), tls_client());
  ASSERT_TRUE(pongs(good));
  RawClient plain(port());
  ASSERT_TRUE(plain.connected());
  v1::Hello hello;
  hello.set_protocol_version(1);
  hello.set_robot_id("plain-robot");
  ASSERT_TRUE(plain.send(MessageType::kHello, hello));
  EXPECT_TRUE(plain.wait_closed(2s));
  EXPECT_TRUE(pongs(good));
}

TEST_F(TlsSystemTest, ARequiredClientCertificateIsChecked) {
  start([](server::ServerConfig& c) {
    c.tls.client_ca_file = test_certificate("ca.pem");
    c.tls.require_client_certificate = true;
  });
  // With the client certificate of the server's client CA: served.
  RawClientOptions with_certificate;
  with_certificate.tls = testing::test_client_tls(
      {test_certificate("ca.pem"), "", test_certificate("client.pem"), test_certificate("client.key")});
  RawClient good(port(), with_certificate);
  EXPECT_TRUE(pongs(good));

  // None, or one from another CA: refused in the handshake (TLS 1.3: the
  // client learns it from the server's alert at its first read).
  RawClientOptions other;
  other.tls = testing::test_client_tls(
      {test_certificate("ca.pem"), "", test_certificate("other-client.pem"), test_certificate("other-client.key")});
  for (RawClientOptions options : {tls_client(), other}) {
    RawClient refused(port(), options);
    v1::Ping ping;
    refused.send(MessageType::kPing, ping);
    EXPECT_FALSE(refused.read(5s));
    ASSERT_TRUE(refused.closed());
    const std::optional<transport::TlsFailure> failure = refused.transport().tls_failure(refused.close_error());
    ASSERT_TRUE(failure) << refused.close_error().message();
    EXPECT_TRUE(failure->certificate) << failure->reason;
    EXPECT_NE(failure->reason.find("the server refused this client's certificate"), std::string::npos)
        << failure->reason;
  }

  // The SDK says the same as kCertificateRejected.
  sdk::TlsOptions tls;
  tls.ca_file = test_certificate("ca.pem");
  const sdk::ConnectionStatus s = first_failure(tls);
  EXPECT_EQ(s.last_error, sdk::Result::kCertificateRejected) << sdk::to_string(s.last_error) << ": " << s.message;
  EXPECT_NE(s.message.find("certificate required"), std::string::npos) << s.message;
  EXPECT_TRUE(pongs(good));
}

TEST_F(TlsSystemTest, TheServerRefusesToStartWithAKeyThatIsNotItsCertificates) {
  auto store = storage::MapStore::open(std::filesystem::temp_directory_path() /
                                       ("vlp-tls-system-key-" + std::to_string(::getpid()) + ".db"));
  ASSERT_TRUE(store.ok());
  server::ServerConfig config;
  config.listen_address = "127.0.0.1";
  config.port = 0;
  config.admin_token = "tls-system-test-bootstrap-admin";
  testing::use_test_tls(config);
  config.tls.private_key_file = test_certificate("client.key");
  server::Server s(config, std::make_shared<server::StoreMapSource>(std::shared_ptr<storage::MapStore>(std::move(*store))));
  const Status started = s.start();
  ASSERT_FALSE(started.ok());
  EXPECT_NE(started.error().message.find("does not belong to tls.certificate_file"), std::string::npos)
      << started.error().message;
}

}  // namespace
}  // namespace vlp
