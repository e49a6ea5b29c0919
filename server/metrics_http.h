#pragma once
// A deliberately tiny HTTP/1.0 endpoint: GET /metrics answers the Prometheus
// text exposition, anything else 404. One request per connection, a 5 s
// timeout and an 8 KiB request limit: it serves a scraper, not browsers.
// At most kMaxMetricsConnections are served at once (more are closed at
// once, unanswered), and accept failures back off (accept_backoff.h), so
// neither a flood of scrapers nor the descriptor limit costs the robots'
// I/O thread more than a few descriptors and a log line.
//
// Thread safety: runs on the acceptor's executor, the server's single I/O
// thread (the count of open connections relies on that).

#include <cstdint>
#include <functional>
#include <string>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>

namespace vlp::server {

inline constexpr std::size_t kMaxMetricsRequestBytes = 8192;
// A scraper or two, and an operator's curl.
inline constexpr std::size_t kMaxMetricsConnections = 8;

// Accepts until the acceptor is closed; `render` builds the body.
boost::asio::awaitable<void> serve_metrics(boost::asio::ip::tcp::acceptor& acceptor,
                                           std::function<std::string()> render);

}  // namespace vlp::server
