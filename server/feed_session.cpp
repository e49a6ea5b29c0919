#include "server/feed_session.h"

#include <optional>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/this_coro.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <spdlog/spdlog.h>

#include "server/feed_subprotocol.h"

namespace vlp::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using asio::awaitable;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

struct FeedConnection {
  FeedConnection(beast::tcp_stream stream, std::shared_ptr<FeedSubscription> s)
      : ws(std::move(stream)), wake(ws.get_executor()), subscription(std::move(s)) {}

  void close_socket() {
    boost::system::error_code ignored;
    beast::get_lowest_layer(ws).socket().close(ignored);
  }
  // The first reason wins: a later error is its consequence.
  void end(FeedDropReason r, std::string text) {
    if (reason) return;
    reason = r;
    why = std::move(text);
  }

  websocket::stream<beast::tcp_stream> ws;
  asio::steady_timer wake;  // the writer waits on it for messages; cancel() wakes it
  std::shared_ptr<FeedSubscription> subscription;
  bool writing = false;
  bool reader_done = false;
  std::optional<FeedDropReason> reason;
  std::string why;
};

// Serves control frames while it waits; any data message ends the subscriber.
awaitable<void> read_loop(std::shared_ptr<FeedConnection> c) {
  beast::flat_buffer buffer;
  auto [ec, n] = co_await c->ws.async_read(buffer, kTuple);
  if (!ec) {
    c->end(FeedDropReason::kClientMessage, "it sent a data message; the feed takes none");
  } else if (ec == websocket::error::message_too_big) {
    c->end(FeedDropReason::kClientMessage,
           "it sent a message over " + std::to_string(kMaxFeedClientMessageBytes) + " bytes");
  } else if (ec == beast::error::timeout) {
    c->end(FeedDropReason::kTimeout, "nothing received (not even a pong) for " +
                                         std::to_string(kFeedIdleTimeout.count()) + " s");
  }
  // Otherwise it closed, or the socket did: nothing to tell.
  c->reader_done = true;
  c->wake.cancel();
}

websocket::close_reason close_frame_for(FeedDropReason reason) {
  switch (reason) {
    case FeedDropReason::kSlow: return {websocket::close_code::policy_error, "too slow: the feed's queue was full"};
    case FeedDropReason::kClientMessage:
      return {websocket::close_code::policy_error, "the feed takes no messages from subscribers"};
    case FeedDropReason::kTimeout: break;
  }
  return {websocket::close_code::going_away, "timeout"};
}

void log_spawn_failure(std::exception_ptr e) {
  if (!e) return;
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& ex) {
    spdlog::warn("feed reader failed: {}", ex.what());
  }
}

}  // namespace

awaitable<void> serve_feed(beast::tcp_stream stream, HttpRequest request,
                           std::shared_ptr<FeedSubscription> subscription, PositionFeed& feed, Metrics& metrics,
                           FeedPeer peer) {
  auto c = std::make_shared<FeedConnection>(std::move(stream), subscription);
  const std::string who = "feed: subscriber " + std::to_string(subscription->id()) + " (" + peer.address +
                          ", building '" + subscription->building() + "')";
  boost::system::error_code ignored;
  beast::get_lowest_layer(c->ws).socket().set_option(
      asio::socket_base::send_buffer_size(kFeedSocketSendBufferBytes), ignored);
  // The WebSocket's own timeouts replace the HTTP stream's (Beast's rule).
  beast::get_lowest_layer(c->ws).expires_never();
  c->ws.set_option(websocket::stream_base::timeout{kFeedHandshakeTimeout, kFeedIdleTimeout, true});
  if (peer.answer_subprotocol) {
    c->ws.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
      response.set(beast::http::field::sec_websocket_protocol, kFeedSubprotocol);
    }));
  }
  c->ws.read_message_max(kMaxFeedClientMessageBytes);
  c->ws.text(true);
  auto [accept_ec] = co_await c->ws.async_accept(request, kTuple);
  if (accept_ec) {
    spdlog::info("{}: the WebSocket handshake failed: {}", who, accept_ec.message());
    feed.unsubscribe(subscription);
    c->close_socket();
    co_return;
  }
  spdlog::info("{} subscribed", who);
  subscription->set_wake([weak = std::weak_ptr<FeedConnection>(c)] {
    const auto conn = weak.lock();
    if (!conn) return;
    if (const auto dropped = conn->subscription->dropped(); dropped && conn->writing) {
      // Its socket is full: no close frame can get through. Closing ends the stuck write.
      conn->end(FeedDropReason::kSlow, *dropped);
      conn->close_socket();
    }
    conn->wake.cancel();
  });
  const auto executor = co_await asio::this_coro::executor;
  asio::co_spawn(executor, read_loop(c), log_spawn_failure);

  std::uint64_t written = 0;
  bool socket_failed = false;
  while (!c->reason && !c->reader_done && !socket_failed) {
    if (std::optional<std::string> dropped = subscription->dropped()) {
      c->end(FeedDropReason::kSlow, *dropped);
      break;
    }
    const std::vector<FeedMessage> batch = subscription->take();
    if (batch.empty()) {
      c->wake.expires_at(asio::steady_timer::time_point::max());
      co_await c->wake.async_wait(kTuple);
      continue;
    }
    for (const FeedMessage& message : batch) {
      c->writing = true;
      auto [ec, n] = co_await c->ws.async_write(asio::buffer(*message), kTuple);
      c->writing = false;
      if (ec) {
        socket_failed = true;
        break;
      }
      ++written;
    }
  }
  if (c->reason) {
    // kSlow is counted by the hub, which dropped it.
    if (*c->reason != FeedDropReason::kSlow) {
      metrics.feed_dropped_by_reason[static_cast<std::size_t>(*c->reason)].fetch_add(1, std::memory_order_relaxed);
    }
    spdlog::warn("{} closed after {} messages: {}", who, written, c->why);
    if (*c->reason != FeedDropReason::kTimeout && c->ws.is_open()) {
      // Bounded by kFeedHandshakeTimeout, which covers the closing handshake.
      auto [close_ec] = co_await c->ws.async_close(close_frame_for(*c->reason), kTuple);
      if (close_ec) spdlog::debug("{}: no closing handshake: {}", who, close_ec.message());
    }
  } else {
    spdlog::info("{} left after {} messages", who, written);
  }
  feed.unsubscribe(subscription);
  subscription->set_wake({});
  c->close_socket();  // ends the reader, whatever it waits for
}

awaitable<void> run_feed_ticker(PositionFeed& feed, MapRegistry& maps) {
  asio::steady_timer timer(co_await asio::this_coro::executor);
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t tick = 0;; ++tick) {
    next += kFeedTickInterval;
    const auto now = std::chrono::steady_clock::now();
    // Behind (a stalled machine): carry on from now rather than catch up in a burst.
    if (now > next + 10 * kFeedTickInterval) next = now;
    timer.expires_at(next);
    auto [ec] = co_await timer.async_wait(kTuple);
    if (ec) co_return;
    if (tick % kFeedTicksPerMapCheck == 0) feed.maps_seen(maps.catalogue());
    feed.flush_due(std::chrono::steady_clock::now().time_since_epoch());
    feed.wake_ready();
  }
}

}  // namespace vlp::server
