#pragma once
// The responses the HTTP side sends, built in one place: JSON bodies
// (application/json), Prometheus text, and every error as
//   {"error": {"code": <HTTP status>, "message": "..."}}
// so that a client handles one error shape whatever went wrong.
//
// Thread safety: pure functions.

#include <chrono>
#include <functional>
#include <string>
#include <string_view>

#include <ostream>  // before Beast: Boost 1.81's core/detail/string_view.hpp needs it and lacks it

#include <boost/asio/awaitable.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/status.hpp>
#include <boost/beast/http/string_body.hpp>

#include "server/http_request.h"

namespace vlp::server {

using HttpResponse = boost::beast::http::response<boost::beast::http::string_body>;
using HttpStatus = boost::beast::http::status;

// The connection a request came on, as far as answering it cares.
struct HttpPeer {
  std::string address;          // without the port: the credential throttle's key
  int credential_failures = 0;  // wrong tokens on this connection
};

// Takes a connection over after its request was accepted for an upgrade
// (a WebSocket: feed_session.h); the connection is then its alone.
using HttpUpgrade = std::function<boost::asio::awaitable<void>(boost::beast::tcp_stream, HttpRequest)>;

// A response, and what the connection does around it.
struct HttpReply {
  HttpResponse response;
  // Sent only after this (a wrong credential's throttle delay).
  std::chrono::steady_clock::duration delay{};
  bool close = false;  // the connection closes after the response
  // Set: `response` is not sent; the connection goes to `upgrade`.
  HttpUpgrade upgrade;
};

HttpResponse json_response(HttpStatus status, std::string body);
HttpResponse text_response(HttpStatus status, std::string body, std::string_view content_type);
// The error body above; the message names what was wrong.
std::string error_json(HttpStatus status, std::string_view message);
HttpResponse error_response(HttpStatus status, std::string_view message);

}  // namespace vlp::server
