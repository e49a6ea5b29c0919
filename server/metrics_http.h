#pragma once
// A deliberately tiny HTTP/1.0 endpoint: GET /metrics answers the Prometheus
// text exposition, anything else 404. One request per connection, a 5 s
// timeout and an 8 KiB request limit: it serves a scraper, not browsers.
//
// Thread safety: runs on the I/O context's strand given at construction.

#include <cstdint>
#include <functional>
#include <string>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>

namespace vlp::server {

inline constexpr std::size_t kMaxMetricsRequestBytes = 8192;

// Accepts until the acceptor is closed; `render` builds the body.
boost::asio::awaitable<void> serve_metrics(boost::asio::ip::tcp::acceptor& acceptor,
                                           std::function<std::string()> render);

}  // namespace vlp::server
