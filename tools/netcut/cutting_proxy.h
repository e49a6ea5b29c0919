#pragma once
// A TCP proxy on 127.0.0.1 port 0 in front of a server, to test a robot's
// reconnect (tests/admin/replay_command_test.cpp, vlp-netcut for
// scripts/determinism.sh): it forwards both ways and, each time the clients
// have sent another `every_bytes` through it or `every` has passed since
// the last cut (whichever rule is set; at most `max_cuts` times), closes
// every connection it carries at once, as a dropped Wi-Fi link ends them.
// Later connections are forwarded as usual. Runs its own io_context on one
// thread.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <boost/asio/buffer.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

namespace vlp::netcut {

struct CutRule {
  std::uint64_t every_bytes = 0;       // 0: not by bytes
  std::chrono::milliseconds every{0};  // 0: not by time (counted from the first connection)
  int max_cuts = 1;
};

class CuttingProxy {
 public:
  CuttingProxy(std::uint16_t server_port, CutRule rule)
      : server_(boost::asio::ip::make_address("127.0.0.1"), server_port),
        acceptor_(io_, {boost::asio::ip::make_address("127.0.0.1"), 0}),
        timer_(io_),
        rule_(rule) {
    accept();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~CuttingProxy() {
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }
  CuttingProxy(const CuttingProxy&) = delete;
  CuttingProxy& operator=(const CuttingProxy&) = delete;

  std::uint16_t port() const { return acceptor_.local_endpoint().port(); }
  int cuts() const { return cuts_.load(); }
  int connections() const { return connections_.load(); }
  std::uint64_t bytes_up() const { return bytes_up_.load(); }

 private:
  using tcp = boost::asio::ip::tcp;
  struct Link {
    explicit Link(boost::asio::io_context& io) : client(io), server(io) {}
    tcp::socket client;
    tcp::socket server;
    std::array<char, 16384> up{};    // client -> server
    std::array<char, 16384> down{};  // server -> client
  };

  void accept() {
    auto link = std::make_shared<Link>(io_);
    acceptor_.async_accept(link->client, [this, link](const boost::system::error_code& ec) {
      if (ec) return;
      if (connections_.fetch_add(1) == 0) arm_timer();
      boost::system::error_code connect_ec;
      link->server.connect(server_, connect_ec);
      if (!connect_ec) {
        links_.push_back(link);
        pump_up(link);
        pump_down(link);
      }
      accept();
    });
  }

  void pump_up(const std::shared_ptr<Link>& link) {
    link->client.async_read_some(boost::asio::buffer(link->up), [this, link](const boost::system::error_code& ec,
                                                                             std::size_t n) {
      if (ec) return close(*link);
      boost::asio::async_write(link->server, boost::asio::buffer(link->up.data(), n),
                               [this, link, n](const boost::system::error_code& wec, std::size_t) {
                                 if (wec) return close(*link);
                                 up_bytes_ += n;
                                 bytes_up_.store(up_bytes_);
                                 if (rule_.every_bytes > 0 && cuts_.load() < rule_.max_cuts &&
                                     up_bytes_ >= rule_.every_bytes * static_cast<std::uint64_t>(cuts_.load() + 1)) {
                                   cut();
                                   return;
                                 }
                                 pump_up(link);
                               });
    });
  }

  void pump_down(const std::shared_ptr<Link>& link) {
    link->server.async_read_some(boost::asio::buffer(link->down), [this, link](const boost::system::error_code& ec,
                                                                               std::size_t n) {
      if (ec) return close(*link);
      boost::asio::async_write(link->client, boost::asio::buffer(link->down.data(), n),
                               [this, link](const boost::system::error_code& wec, std::size_t) {
                                 if (wec) return close(*link);
                                 pump_down(link);
                               });
    });
  }

  void arm_timer() {
    if (rule_.every.count() <= 0 || cuts_.load() >= rule_.max_cuts) return;
    timer_.expires_after(rule_.every);
    timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec) return;
      cut();
      arm_timer();
    });
  }

  void cut() {
    cuts_.fetch_add(1);
    close_all();
  }

  static void close(Link& link) {
    boost::system::error_code ec;
    link.client.close(ec);
    link.server.close(ec);
  }
  void close_all() {
    for (const auto& link : links_) close(*link);
    links_.clear();
  }

  boost::asio::io_context io_;
  tcp::endpoint server_;
  tcp::acceptor acceptor_;
  boost::asio::steady_timer timer_;
  const CutRule rule_;
  std::thread thread_;
  // io_ thread only.
  std::vector<std::shared_ptr<Link>> links_;
  std::uint64_t up_bytes_ = 0;
  std::atomic<int> cuts_{0};
  std::atomic<int> connections_{0};
  std::atomic<std::uint64_t> bytes_up_{0};
};

}  // namespace vlp::netcut
