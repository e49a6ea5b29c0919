#include "server/http_server.h"

#include <array>
#include <memory>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/this_coro.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <spdlog/spdlog.h>

#include "server/accept_backoff.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::awaitable;
using asio::ip::tcp;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

std::string address_of(const tcp::socket& socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  return ec ? std::string("?") : endpoint.address().to_string();
}

// The parser refused the request (as opposed to the peer going away).
bool is_refused_request(const beast::error_code& ec) {
  if (ec.category() != beast::http::make_error_code(http::error::header_limit).category()) return false;
  return ec != http::error::end_of_stream && ec != http::error::partial_message;
}

// Stops sending, reads what the client still sends (bounded), then closes:
// a close with unread bytes would reset the connection, and the client
// could lose the response it has not read yet.
awaitable<void> linger_and_close(beast::tcp_stream& stream) {
  beast::error_code ignored;
  stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
  std::array<char, 4096> sink{};
  std::size_t drained = 0;
  stream.expires_after(kHttpLingerTimeout);
  while (drained < kMaxHttpLingerBytes) {
    auto [ec, n] = co_await stream.async_read_some(asio::buffer(sink), kTuple);
    if (ec) break;
    drained += n;
  }
  stream.socket().close(ignored);
}

void finish(HttpResponse& response, unsigned version, bool head, bool keep_alive) {
  response.version(version);
  response.keep_alive(keep_alive);
  response.prepare_payload();
  // HEAD: the headers GET would send (Content-Length included), no body.
  if (head) response.body().clear();
}

// A place among max_connections, given back when the connection ends or
// is upgraded. All on the acceptor's thread.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::shared_ptr<std::size_t> open) : open_(std::move(open)) { ++*open_; }
  ConnectionSlot(ConnectionSlot&& other) noexcept : open_(std::move(other.open_)) {}
  ConnectionSlot& operator=(ConnectionSlot&&) = delete;
  ~ConnectionSlot() { release(); }
  void release() {
    if (open_) --*open_;
    open_.reset();
  }

 private:
  std::shared_ptr<std::size_t> open_;
};

awaitable<void> serve_connection(tcp::socket socket, std::shared_ptr<const HttpHandler> handler,
                                 HttpServerLimits limits, HttpStatusCounter count_status, ConnectionSlot slot) {
  const auto counted = [&](unsigned status) {
    if (count_status) count_status(status);
  };
  HttpPeer peer{address_of(socket), 0};
  beast::tcp_stream stream(std::move(socket));
  beast::flat_buffer buffer(kMaxHttpHeaderBytes + kMaxHttpBodyBytes);
  for (std::size_t served = 0; served < kMaxHttpRequestsPerConnection; ++served) {
    HttpRequestParser parser;
    configure_request_parser(parser);
    // One deadline for the whole request, from the moment it is awaited:
    // bytes arriving do not extend it.
    stream.expires_after(limits.request_timeout);
    auto [ec, n] = co_await http::async_read(stream, buffer, parser, kTuple);
    if (ec) {
      // Timed out (the stream is closed), or the peer went away: nothing to answer.
      if (!is_refused_request(ec)) co_return;
      const HttpRequestError error = request_error_for(ec);
      spdlog::debug("http: request from {} refused ({}): {}", peer.address, static_cast<unsigned>(error.status),
                    error.message);
      HttpResponse response = error_response(error.status, error.message);
      finish(response, 11, false, false);
      counted(static_cast<unsigned>(error.status));
      stream.expires_after(kHttpWriteTimeout);
      auto [write_ec, written] = co_await http::async_write(stream, response, kTuple);
      if (!write_ec) co_await linger_and_close(stream);
      co_return;
    }
    const HttpRequest& request = parser.get();
    HttpReply reply = (*handler)(request, peer);
    if (reply.upgrade) {
      counted(101);
      spdlog::debug("http: {} {} {} -> upgrade", peer.address, std::string(request.method_string()),
                    std::string(request.target()));
      slot.release();
      co_await reply.upgrade(std::move(stream), parser.release());
      co_return;
    }
    if (reply.delay > std::chrono::steady_clock::duration::zero()) {
      asio::steady_timer wait(co_await asio::this_coro::executor);
      wait.expires_after(reply.delay);
      co_await wait.async_wait(kTuple);
    }
    const bool keep_alive = !reply.close && request.keep_alive() && served + 1 < kMaxHttpRequestsPerConnection;
    spdlog::debug("http: {} {} {} -> {}", peer.address, std::string(request.method_string()),
                  std::string(request.target()), static_cast<unsigned>(reply.response.result()));
    finish(reply.response, request.version(), request.method() == http::verb::head, keep_alive);
    counted(static_cast<unsigned>(reply.response.result_int()));
    stream.expires_after(kHttpWriteTimeout);
    auto [write_ec, written] = co_await http::async_write(stream, reply.response, kTuple);
    if (write_ec) co_return;
    if (!keep_alive) {
      co_await linger_and_close(stream);
      co_return;
    }
  }
}

}  // namespace

awaitable<void> serve_http(tcp::acceptor& acceptor, HttpHandler handler, HttpServerLimits limits,
                           HttpStatusCounter count_status) {
  AcceptBackoff backoff("http");
  const auto shared_handler = std::make_shared<const HttpHandler>(std::move(handler));
  // Shared with the connections' slots; all on one thread.
  auto open = std::make_shared<std::size_t>(0);
  bool refusing = false;  // logged once per spell at the cap
  for (;;) {
    std::optional<tcp::socket> accepted = co_await accept_with_backoff(acceptor, acceptor.get_executor(), backoff);
    if (!accepted) co_return;
    tcp::socket socket = std::move(*accepted);
    if (*open >= limits.max_connections) {
      if (!refusing) spdlog::warn("http: {} connections open, the limit; closing more unanswered", *open);
      refusing = true;
      boost::system::error_code ignored;
      socket.close(ignored);
      continue;
    }
    refusing = false;
    asio::co_spawn(acceptor.get_executor(),
                   serve_connection(std::move(socket), shared_handler, limits, count_status, ConnectionSlot(open)),
                   [](std::exception_ptr e) {
                     if (!e) return;
                     try {
                       std::rethrow_exception(e);
                     } catch (const std::exception& ex) {
                       spdlog::warn("http connection failed: {}", ex.what());
                     }
                   });
  }
}

}  // namespace vlp::server
