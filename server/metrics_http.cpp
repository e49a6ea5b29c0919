#include "server/metrics_http.h"

#include <chrono>
#include <memory>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/experimental/awaitable_operators.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <spdlog/spdlog.h>

#include "server/accept_backoff.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;
using asio::awaitable;
using asio::ip::tcp;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);
constexpr std::chrono::seconds kRequestTimeout{5};

awaitable<void> serve_one(tcp::socket socket, std::function<std::string()> render) {
  using namespace asio::experimental::awaitable_operators;
  asio::streambuf request(kMaxMetricsRequestBytes);
  asio::steady_timer timer(socket.get_executor());
  timer.expires_after(kRequestTimeout);
  // Scrapes are rare: the || operator's allocation is of no concern here.
  auto result = co_await (asio::async_read_until(socket, request, "\r\n\r\n", kTuple) || timer.async_wait(kTuple));
  if (result.index() != 0) co_return;  // timed out
  auto [ec, n] = std::get<0>(result);
  if (ec) co_return;
  const std::string head(asio::buffers_begin(request.data()), asio::buffers_begin(request.data()) + static_cast<std::ptrdiff_t>(n));
  std::string response;
  if (head.rfind("GET /metrics ", 0) == 0 || head.rfind("GET /metrics?", 0) == 0) {
    const std::string body = render();
    response = "HTTP/1.0 200 OK\r\nContent-Type: text/plain; version=0.0.4\r\nContent-Length: " +
               std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  } else {
    response = "HTTP/1.0 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n";
  }
  co_await asio::async_write(socket, asio::buffer(response), kTuple);
  boost::system::error_code ignored;
  socket.shutdown(tcp::socket::shutdown_both, ignored);
}

}  // namespace

awaitable<void> serve_metrics(tcp::acceptor& acceptor, std::function<std::string()> render) {
  AcceptBackoff backoff("metrics");
  asio::steady_timer pause(acceptor.get_executor());
  // Shared with the requests' completion handlers; all on the I/O thread.
  auto open = std::make_shared<std::size_t>(0);
  bool refusing = false;  // logged once per spell at the cap
  for (;;) {
    auto [ec, socket] = co_await acceptor.async_accept(kTuple);
    if (ec) {
      if (ec == asio::error::operation_aborted || !acceptor.is_open()) co_return;
      if (const auto wait = backoff.failed(ec); wait.count() > 0) {
        pause.expires_after(wait);
        co_await pause.async_wait(kTuple);
      }
      continue;
    }
    backoff.succeeded();
    if (*open >= kMaxMetricsConnections) {
      if (!refusing) spdlog::warn("metrics: {} connections open, the limit; closing more unanswered", *open);
      refusing = true;
      boost::system::error_code ignored;
      socket.close(ignored);
      continue;
    }
    refusing = false;
    ++*open;
    asio::co_spawn(acceptor.get_executor(), serve_one(std::move(socket), render), [open](std::exception_ptr e) {
      --*open;
      if (!e) return;
      try {
        std::rethrow_exception(e);
      } catch (const std::exception& ex) {
        spdlog::warn("metrics request failed: {}", ex.what());
      }
    });
  }
}

}  // namespace vlp::server
