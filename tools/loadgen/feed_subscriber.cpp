#include "tools/loadgen/feed_subscriber.h"

#include <chrono>
#include <cstdlib>
#include <string_view>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/this_coro.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket.hpp>

namespace vlp::loadgen {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

std::int64_t unix_ns_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The number after "key": in a feed message, without a JSON parser: the
// subscriber must keep up with thousands of messages a second on one thread.
std::int64_t number_after(std::string_view text, std::string_view key) {
  const std::size_t at = text.find(key);
  if (at == std::string_view::npos) return 0;
  return std::strtoll(text.data() + at + key.size(), nullptr, 10);
}

}  // namespace

asio::awaitable<void> run_feed_subscriber(asio::ip::tcp::endpoint http, std::string building, std::string credential,
                                          std::chrono::steady_clock::time_point stop_at, FeedStats& stats) {
  websocket::stream<beast::tcp_stream> ws(co_await asio::this_coro::executor);
  auto [connect_ec] = co_await beast::get_lowest_layer(ws).async_connect(http, kTuple);
  if (connect_ec) {
    ++stats.failures;
    stats.last_failure = "connect: " + connect_ec.message();
    co_return;
  }
  beast::get_lowest_layer(ws).expires_never();
  ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::client));
  ws.set_option(websocket::stream_base::decorator([credential](websocket::request_type& request) {
    request.set(beast::http::field::authorization, "Bearer " + credential);
  }));
  auto [handshake_ec] = co_await ws.async_handshake(http.address().to_string() + ":" + std::to_string(http.port()),
                                                    "/api/v1/buildings/" + building + "/feed", kTuple);
  if (handshake_ec) {
    ++stats.failures;
    stats.last_failure = "upgrade: " + handshake_ec.message();
    co_return;
  }
  ++stats.subscribed;
  // Ends the reads at stop_at.
  asio::steady_timer stop(co_await asio::this_coro::executor);
  stop.expires_at(stop_at);
  stop.async_wait([&](const boost::system::error_code& ec) {
    if (!ec) beast::get_lowest_layer(ws).cancel();
  });
  beast::flat_buffer buffer;
  for (;;) {
    buffer.clear();
    auto [ec, n] = co_await ws.async_read(buffer, kTuple);
    if (ec) {
      if (std::chrono::steady_clock::now() < stop_at) {
        ++stats.failures;
        stats.last_failure = "read: " + ec.message() + " (close: " + std::string(ws.reason().reason.c_str()) + ")";
      }
      break;
    }
    if (!stats.recording) continue;
    ++stats.messages;
    const std::string text = beast::buffers_to_string(buffer.data());
    if (text.find("\"type\":\"position\"") == std::string::npos) continue;
    ++stats.positions;
    const std::int64_t answered = number_after(text, "\"answered_unix_ns\":");
    const std::int64_t delay_ns = unix_ns_now() - answered;
    stats.delays_us.push_back(static_cast<std::uint32_t>(std::max<std::int64_t>(0, delay_ns / 1000)));
  }
  stop.cancel();
}

}  // namespace vlp::loadgen
