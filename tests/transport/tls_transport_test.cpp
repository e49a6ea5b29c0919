// TlsTransport over loopback, both ends in one io_context, with the test
// certificates made at build time (VLP_TEST_CERTIFICATES_DIR): what one
// read_some() returns, writes larger than a record, the ends of a stream,
// and a peer that is not TLS.
#include "transport/tls_transport.h"

#include <chrono>
#include <functional>
#include <optional>
#include <cstdint>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <gtest/gtest.h>

#include "transport/tls_context.h"

namespace vlp::transport {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using boost::system::error_code;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

std::string cert(const std::string& name) { return std::string(VLP_TEST_CERTIFICATES_DIR) + "/" + name; }

// A connected pair: the server's end and the client's, handshakes done.
struct Pair {
  std::unique_ptr<TlsTransport> server;
  std::unique_ptr<TlsTransport> client;
};

class TlsTransportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    TlsServerSettings server_settings;
    server_settings.certificate_file = cert("server.pem");
    server_settings.private_key_file = cert("server.key");
    auto server_context = make_server_context(server_settings);
    ASSERT_TRUE(server_context.ok()) << server_context.error().message;
    server_context_ = *server_context;
    TlsClientSettings client_settings;
    client_settings.ca_file = cert("ca.pem");
    auto client_context = make_client_context(client_settings);
    ASSERT_TRUE(client_context.ok()) << client_context.error().message;
    client_context_ = *client_context;
  }

  // Runs `body` as a coroutine until it finishes (at most 10 s).
  void run(std::function<asio::awaitable<void>()> body) {
    bool finished = false;
    asio::co_spawn(io_, [&]() -> asio::awaitable<void> {
      co_await body();
      finished = true;
    }, [](std::exception_ptr e) { if (e) std::rethrow_exception(e); });
    io_.run_for(std::chrono::seconds(10));
    io_.restart();
    EXPECT_TRUE(finished) << "the exchange did not finish within 10 s";
  }

  asio::awaitable<Pair> connect() {
    tcp::acceptor acceptor(io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    tcp::socket client_socket(io_);
    co_await client_socket.async_connect(acceptor.local_endpoint(), asio::use_awaitable);
    tcp::socket accepted = co_await acceptor.async_accept(asio::use_awaitable);
    Pair pair;
    pair.server = TlsTransport::server(std::move(accepted), server_context_);
    auto client = TlsTransport::client(std::move(client_socket), client_context_, "localhost");
    EXPECT_TRUE(client.ok());
    pair.client = std::move(*client);
    // Both handshakes at once: each needs the other's flights.
    error_code server_ec = asio::error::would_block;
    asio::co_spawn(io_, [&]() -> asio::awaitable<void> { server_ec = co_await pair.server->handshake(); },
                   asio::detached);
    const error_code client_ec = co_await pair.client->handshake();
    asio::steady_timer wait(io_);
    while (server_ec == asio::error::would_block) {
      wait.expires_after(std::chrono::milliseconds(1));
      co_await wait.async_wait(kTuple);
    }
    EXPECT_FALSE(client_ec) << client_ec.message();
    EXPECT_FALSE(server_ec) << server_ec.message();
    co_return pair;
  }

  asio::io_context io_;
  std::shared_ptr<TlsContext> server_context_;
  std::shared_ptr<TlsContext> client_context_;
};

TEST_F(TlsTransportTest, OneReadReturnsEveryRecordAlreadyArrived) {
  run([&]() -> asio::awaitable<void> {
    Pair pair = co_await connect();
    EXPECT_EQ(pair.server->describe().rfind("TLSv1.3 ", 0), 0u) << pair.server->describe();
    // Ten writes, ten records of 1,000 bytes each.
    std::vector<std::uint8_t> record(1000);
    for (int i = 0; i < 10; ++i) {
      std::fill(record.begin(), record.end(), static_cast<std::uint8_t>(i));
      const asio::const_buffer one[] = {asio::buffer(record)};
      auto [ec, n] = co_await pair.client->write(one);
      EXPECT_FALSE(ec);
      EXPECT_EQ(n, record.size());
    }
    // Let them all arrive, then one read takes them all (Asio's TLS stream
    // gave one record per read).
    asio::steady_timer wait(io_);
    wait.expires_after(std::chrono::milliseconds(50));
    co_await wait.async_wait(kTuple);
    std::vector<std::uint8_t> into(64 * 1024);
    auto [ec, n] = co_await pair.server->read_some(asio::buffer(into), {});
    EXPECT_FALSE(ec) << ec.message();
    EXPECT_EQ(n, 10'000u);
    std::size_t misplaced = 0;
    for (std::size_t i = 0; i < n; ++i) misplaced += into[i] != i / 1000 ? 1 : 0;
    EXPECT_EQ(misplaced, 0u) << "bytes out of order";
  });
}

TEST_F(TlsTransportTest, AWriteLargerThanManyRecordsArrivesWholeAndInOrder) {
  run([&]() -> asio::awaitable<void> {
    Pair pair = co_await connect();
    // 1 MiB: more than the socket buffers hold, so writing waits for the reader.
    std::vector<std::uint8_t> big(1 << 20);
    std::iota(big.begin(), big.end(), std::uint8_t{0});
    bool written = false;
    asio::co_spawn(io_, [&]() -> asio::awaitable<void> {
      const asio::const_buffer all[] = {asio::buffer(big)};
      auto [ec, n] = co_await pair.client->write(all);
      EXPECT_FALSE(ec);
      EXPECT_EQ(n, big.size());
      written = true;
    }, asio::detached);
    std::vector<std::uint8_t> got;
    std::vector<std::uint8_t> into(20'000);
    while (got.size() < big.size()) {
      auto [ec, n] = co_await pair.server->read_some(asio::buffer(into), {});
      if (ec) {
        ADD_FAILURE() << ec.message();
        break;
      }
      got.insert(got.end(), into.begin(), into.begin() + static_cast<std::ptrdiff_t>(n));
    }
    EXPECT_TRUE(got == big);
    asio::steady_timer wait(io_);
    for (int i = 0; i < 100 && !written; ++i) {
      wait.expires_after(std::chrono::milliseconds(5));
      co_await wait.async_wait(kTuple);
    }
    EXPECT_TRUE(written);
  });
}

TEST_F(TlsTransportTest, APeerThatClosesIsTheEndOfTheStream) {
  run([&]() -> asio::awaitable<void> {
    Pair pair = co_await connect();
    pair.client->close();  // no close_notify (transport.h says why)
    std::vector<std::uint8_t> into(1024);
    auto [ec, n] = co_await pair.server->read_some(asio::buffer(into), {});
    EXPECT_TRUE(is_end_of_stream(ec)) << ec.message();
    EXPECT_EQ(n, 0u);
    EXPECT_FALSE(pair.server->tls_failure(ec).has_value());
  });
}

TEST_F(TlsTransportTest, ReadsAfterCloseAreAbortedNotSentToTheDescriptor) {
  run([&]() -> asio::awaitable<void> {
    Pair pair = co_await connect();
    pair.server->close();
    std::vector<std::uint8_t> into(1024);
    auto [ec, n] = co_await pair.server->read_some(asio::buffer(into), {});
    EXPECT_EQ(ec, asio::error::operation_aborted);
    const asio::const_buffer some[] = {asio::buffer(into)};
    auto [wec, wn] = co_await pair.server->write(some);
    EXPECT_EQ(wec, asio::error::operation_aborted);
  });
}

TEST_F(TlsTransportTest, APlainTcpPeerIsNamedAsNotSpeakingTls) {
  run([&]() -> asio::awaitable<void> {
    tcp::acceptor acceptor(io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    tcp::socket plain(io_);
    co_await plain.async_connect(acceptor.local_endpoint(), asio::use_awaitable);
    tcp::socket accepted = co_await acceptor.async_accept(asio::use_awaitable);
    std::unique_ptr<TlsTransport> server = TlsTransport::server(std::move(accepted), server_context_);
    const std::string garbage = "VLP\x01 this is the wire protocol, not TLS";
    co_await asio::async_write(plain, asio::buffer(garbage), asio::use_awaitable);
    const error_code ec = co_await server->handshake();
    EXPECT_TRUE(ec);
    const std::optional<TlsFailure> failure = server->tls_failure(ec);
    EXPECT_TRUE(failure.has_value()) << ec.message();
    if (!failure) co_return;
    EXPECT_FALSE(failure->certificate);
    EXPECT_NE(failure->reason.find("does not speak TLS 1.3"), std::string::npos) << failure->reason;
  });
}

TEST_F(TlsTransportTest, AServerNameTheCertificateDoesNotCarryIsRejected) {
  run([&]() -> asio::awaitable<void> {
    tcp::acceptor acceptor(io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    tcp::socket client_socket(io_);
    co_await client_socket.async_connect(acceptor.local_endpoint(), asio::use_awaitable);
    tcp::socket accepted = co_await acceptor.async_accept(asio::use_awaitable);
    std::unique_ptr<TlsTransport> server = TlsTransport::server(std::move(accepted), server_context_);
    auto client = TlsTransport::client(std::move(client_socket), client_context_, "robots.example.com");
    EXPECT_TRUE(client.ok());
    asio::co_spawn(io_, [&]() -> asio::awaitable<void> { co_await server->handshake(); }, asio::detached);
    const error_code ec = co_await (*client)->handshake();
    EXPECT_TRUE(ec);
    const std::optional<TlsFailure> failure = (*client)->tls_failure(ec);
    EXPECT_TRUE(failure.has_value()) << ec.message();
    if (!failure) co_return;
    EXPECT_TRUE(failure->certificate);
    EXPECT_NE(failure->reason.find("robots.example.com"), std::string::npos) << failure->reason;
  });
}

}  // namespace
}  // namespace vlp::transport
