#include "server/http_request.h"

#include <boost/asio/buffer.hpp>
#include <boost/beast/http/error.hpp>

namespace vlp::server {

namespace http = boost::beast::http;

void configure_request_parser(HttpRequestParser& parser) {
  parser.header_limit(static_cast<std::uint32_t>(kMaxHttpHeaderBytes));
  parser.body_limit(kMaxHttpBodyBytes);
}

HttpRequestError request_error_for(const boost::beast::error_code& ec) {
  if (ec == http::error::header_limit || ec == http::error::buffer_overflow) {
    return {http::status::request_header_fields_too_large,
            "the request line and headers are larger than " + std::to_string(kMaxHttpHeaderBytes) + " bytes"};
  }
  if (ec == http::error::body_limit) {
    return {http::status::payload_too_large,
            "the request body is larger than " + std::to_string(kMaxHttpBodyBytes) + " bytes"};
  }
  return {http::status::bad_request, "malformed HTTP request: " + ec.message()};
}

HttpParse parse_http_request(std::string_view bytes) {
  HttpRequestParser parser;
  configure_request_parser(parser);
  parser.eager(true);
  HttpParse out;
  while (!parser.is_done()) {
    const std::string_view rest = bytes.substr(out.consumed);
    boost::beast::error_code ec;
    const std::size_t used = parser.put(boost::asio::buffer(rest.data(), rest.size()), ec);
    out.consumed += used;
    if (ec == http::error::need_more) {
      if (used == 0 || out.consumed == bytes.size()) return out;  // kIncomplete
      continue;
    }
    if (ec) {
      out.state = HttpParse::State::kRefused;
      out.error = request_error_for(ec);
      return out;
    }
    if (used == 0 && !parser.is_done()) return out;
  }
  out.state = HttpParse::State::kComplete;
  out.request = parser.release();
  return out;
}

}  // namespace vlp::server
