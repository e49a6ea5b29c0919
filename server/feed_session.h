#pragma once
// One live feed subscriber's WebSocket (docs/server.md "Live feed"), after
// its upgrade request passed the credential check (http_service.h) and
// took a subscription of the hub (position_feed.h): accepts the upgrade,
// then a writer sends what the subscription holds, in order, and a reader
// serves pings, pongs and the close (Beast answers control frames only
// while a read is pending).
//
// What closes a subscriber, each logged with its reason and counted in
// vlp_feed_subscribers_dropped_total{reason}:
//   - slow: its queue was full (the hub dropped it): close 1008 "too slow",
//     or the socket closed at once if a write is stuck in a full socket;
//   - timeout: nothing (not even a pong) received for kFeedIdleTimeout (a
//     ping is sent at half of it), or the opening or closing handshake took
//     over kFeedHandshakeTimeout;
//   - client_message: it sent a data message (the feed takes none: 1008),
//     or one over kMaxFeedClientMessageBytes (1009, by Beast).
//
// Also here: the feed ticker, the one timer that sends pending positions,
// notices map versions and wakes the writers, every kFeedTickInterval.
//
// Thread safety: runs on the HTTP thread (the executor of the stream).

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include <boost/asio/awaitable.hpp>
#include <boost/beast/core/tcp_stream.hpp>

#include "server/http_request.h"
#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/position_feed.h"

namespace vlp::server {

inline constexpr std::chrono::seconds kFeedHandshakeTimeout{5};
inline constexpr std::chrono::seconds kFeedIdleTimeout{10};
// A client's messages are refused anyway; this bounds what is read of one.
inline constexpr std::size_t kMaxFeedClientMessageBytes = 1024;
// So that a subscriber that stops reading meets its bounded queue soon,
// not megabytes of kernel buffer later (like the robot port's sockets).
inline constexpr int kFeedSocketSendBufferBytes = 64 * 1024;
// How often the ticker compares the map catalogue's versions.
inline constexpr int kFeedTicksPerMapCheck = 10;

struct FeedPeer {
  std::string address;
  bool answer_subprotocol = false;  // answer with Sec-WebSocket-Protocol: vlp.feed.v1
};

boost::asio::awaitable<void> serve_feed(boost::beast::tcp_stream stream, HttpRequest request,
                                        std::shared_ptr<FeedSubscription> subscription, PositionFeed& feed,
                                        Metrics& metrics, FeedPeer peer);

// Runs until its executor stops.
boost::asio::awaitable<void> run_feed_ticker(PositionFeed& feed, MapRegistry& maps);

}  // namespace vlp::server
