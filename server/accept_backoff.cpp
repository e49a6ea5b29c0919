#include "server/accept_backoff.h"

#include <algorithm>
#include <cerrno>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/error.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <spdlog/spdlog.h>

namespace vlp::server {

bool is_resource_exhaustion(const boost::system::error_code& ec) {
  if (ec.category() != boost::system::system_category()) return false;
  const int e = ec.value();
  return e == EMFILE || e == ENFILE || e == ENOBUFS || e == ENOMEM;
}

std::chrono::milliseconds AcceptBackoff::failed(const boost::system::error_code& ec) {
  namespace error = boost::asio::error;
  if (ec == error::connection_aborted || ec == error::connection_reset || ec == error::try_again ||
      ec == error::interrupted) {
    spdlog::debug("{} accept: {}", listener_, ec.message());
    return std::chrono::milliseconds{0};
  }
  if (failures_++ == 0) {
    episode_started_ = std::chrono::steady_clock::now();
    next_ = kFirstAcceptBackoff;
    spdlog::warn("{} accept failed: {}; retrying every {}..{} ms until it works, logged once{}", listener_,
                 ec.message(), kFirstAcceptBackoff.count(), kMaxAcceptBackoff.count(),
                 is_resource_exhaustion(ec) ? " (the process is at its descriptor or memory limit)" : "");
  }
  const std::chrono::milliseconds wait = next_;
  next_ = std::min(next_ * 2, kMaxAcceptBackoff);
  return wait;
}

void AcceptBackoff::succeeded() {
  if (failures_ == 0) return;
  const auto lasted = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                                            episode_started_);
  spdlog::warn("{} accepting again after {} failed accepts over {} ms", listener_, failures_, lasted.count());
  failures_ = 0;
  next_ = kFirstAcceptBackoff;
}

boost::asio::awaitable<std::optional<boost::asio::ip::tcp::socket>> accept_with_backoff(
    boost::asio::ip::tcp::acceptor& acceptor, const boost::asio::any_io_executor& socket_executor,
    AcceptBackoff& backoff) {
  namespace asio = boost::asio;
  constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);
  for (;;) {
    auto [ec, socket] = co_await acceptor.async_accept(socket_executor, kTuple);
    if (!ec) {
      backoff.succeeded();
      co_return std::move(socket);
    }
    if (ec == asio::error::operation_aborted || !acceptor.is_open()) co_return std::nullopt;
    // EMFILE and friends: the connections already open are served meanwhile.
    if (const auto wait = backoff.failed(ec); wait.count() > 0) {
      asio::steady_timer pause(acceptor.get_executor());
      pause.expires_after(wait);
      co_await pause.async_wait(kTuple);
    }
  }
}

}  // namespace vlp::server
