#pragma once
// HTTP/1.1 on Boost.Beast: the accept loop and one coroutine per
// connection, which reads a request into the parser (http_request.h),
// asks the handler (http_service.h) and writes the answer; keep-alive, at
// most kMaxHttpRequestsPerConnection requests per connection.
//
// What keeps it cheap under abuse:
//   - a deadline per request: the whole request (line, headers, body) must
//     arrive within request_timeout of the server starting to wait for it
//     (after accept, or after the previous response); a client that sends
//     its headers a byte at a time is closed at the deadline whatever it
//     sends. Writes have kHttpWriteTimeout.
//   - the parser's limits: headers over kMaxHttpHeaderBytes are 431, bodies
//     over kMaxHttpBodyBytes 413, other garbage 400; each answered as JSON,
//     then the connection is closed after draining what the client still
//     sends (at most kMaxHttpLingerBytes for kHttpLingerTimeout), so the
//     answer is not lost to a reset.
//   - at most max_connections at once; more are closed at once, unanswered.
//     A connection the handler upgrades (a WebSocket, HttpReply::upgrade)
//     leaves this count: the upgrade's owner bounds its own (the live
//     feed: kMaxFeedSubscribers), and a dashboard's feeds never lock
//     scrapers and probes out.
//   - accept failures back off (accept_backoff.h).
//
// Thread safety: serve_http and the connections run on the acceptor's
// executor, which must be one thread (the count of open connections relies
// on it); the handler is called there.

#include <chrono>
#include <cstddef>
#include <functional>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "server/http_request.h"
#include "server/http_response.h"

namespace vlp::server {

// A scraper or two, a few operators' curl, a dashboard.
inline constexpr std::size_t kMaxHttpConnections = 16;
inline constexpr std::size_t kMaxHttpRequestsPerConnection = 1000;
inline constexpr std::chrono::seconds kHttpWriteTimeout{10};
inline constexpr std::chrono::seconds kHttpLingerTimeout{1};
inline constexpr std::size_t kMaxHttpLingerBytes = 64 * 1024;

using HttpHandler = std::function<HttpReply(const HttpRequest&, HttpPeer&)>;
// Told each response's status (101 for an upgrade), for the metrics.
using HttpStatusCounter = std::function<void(unsigned status)>;

struct HttpServerLimits {
  std::chrono::milliseconds request_timeout{5000};
  std::size_t max_connections = kMaxHttpConnections;
};

// Accepts until the acceptor is closed.
boost::asio::awaitable<void> serve_http(boost::asio::ip::tcp::acceptor& acceptor, HttpHandler handler,
                                        HttpServerLimits limits, HttpStatusCounter count_status = {});

}  // namespace vlp::server
