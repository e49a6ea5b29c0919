#pragma once
// HTTP requests as the server reads them (Boost.Beast's parser), with the
// limits checked while parsing: at most kMaxHttpHeaderBytes of request line
// and headers (431 beyond), at most kMaxHttpBodyBytes of body (413 beyond,
// refused from its Content-Length before the body is read). The parser never
// touches a socket: the connection (http_server.h) reads into it, and tests
// and the fuzzer (tests/fuzz/server) feed it bytes.
//
// Thread safety: pure functions; a parser belongs to one connection.

#include <cstddef>
#include <string>
#include <string_view>

#include <ostream>  // before Beast: Boost 1.81's core/detail/string_view.hpp needs it and lacks it

#include <boost/beast/core/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/status.hpp>
#include <boost/beast/http/string_body.hpp>

namespace vlp::server {

// A request line with a long path and the usual headers of curl, a browser
// or a scraper fit easily; 8 KiB is what nginx and Node allow by default.
inline constexpr std::size_t kMaxHttpHeaderBytes = 8192;
// Every endpoint is a GET: a body is never needed.
inline constexpr std::size_t kMaxHttpBodyBytes = 4096;

using HttpRequest = boost::beast::http::request<boost::beast::http::string_body>;
using HttpRequestParser = boost::beast::http::request_parser<boost::beast::http::string_body>;

// Sets the limits above on a fresh parser.
void configure_request_parser(HttpRequestParser& parser);

// A request that cannot be served, and the status it is answered with.
struct HttpRequestError {
  boost::beast::http::status status = boost::beast::http::status::bad_request;
  std::string message;
};

// The answer to a read that failed with `ec` while parsing: 431 for a header
// over kMaxHttpHeaderBytes, 413 for a body over kMaxHttpBodyBytes, 400 for
// anything else the parser refused.
HttpRequestError request_error_for(const boost::beast::error_code& ec);

// Parses one request from `bytes` (tests, the fuzzer).
struct HttpParse {
  enum class State { kComplete, kIncomplete, kRefused };
  State state = State::kIncomplete;
  HttpRequest request;     // kComplete
  HttpRequestError error;  // kRefused
  std::size_t consumed = 0;
};
HttpParse parse_http_request(std::string_view bytes);

}  // namespace vlp::server
