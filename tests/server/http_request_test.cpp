// The HTTP request parser's limits and refusals, without a socket.
#include "server/http_request.h"

#include <gtest/gtest.h>

namespace vlp::server {
namespace {

namespace http = boost::beast::http;

TEST(HttpRequest, ParsesAGetWithItsHeaders) {
  const HttpParse p =
      parse_http_request("GET /api/v1/buildings?x=1 HTTP/1.1\r\nHost: h\r\nAuthorization: Bearer t\r\n\r\n");
  ASSERT_EQ(p.state, HttpParse::State::kComplete);
  EXPECT_EQ(p.request.method(), http::verb::get);
  EXPECT_EQ(p.request.target(), "/api/v1/buildings?x=1");
  EXPECT_EQ(p.request[http::field::authorization], "Bearer t");
  EXPECT_TRUE(p.request.keep_alive());
}

TEST(HttpRequest, AHeaderCutShortIsIncomplete) {
  EXPECT_EQ(parse_http_request("GET /metrics HTTP/1.1\r\nHost: h\r\n").state, HttpParse::State::kIncomplete);
  EXPECT_EQ(parse_http_request("").state, HttpParse::State::kIncomplete);
}

TEST(HttpRequest, HeadersOverTheLimitAre431) {
  const std::string request =
      "GET / HTTP/1.1\r\nX-Padding: " + std::string(kMaxHttpHeaderBytes, 'a') + "\r\n\r\n";
  const HttpParse p = parse_http_request(request);
  ASSERT_EQ(p.state, HttpParse::State::kRefused);
  EXPECT_EQ(p.error.status, http::status::request_header_fields_too_large);
  EXPECT_NE(p.error.message.find("8192"), std::string::npos) << p.error.message;
}

TEST(HttpRequest, AnOversizedHeaderIsRefusedBeforeItEnds) {
  // No end of header yet: the limit is enough to refuse.
  const HttpParse p = parse_http_request("GET / HTTP/1.1\r\nX: " + std::string(kMaxHttpHeaderBytes + 10, 'a'));
  ASSERT_EQ(p.state, HttpParse::State::kRefused);
  EXPECT_EQ(p.error.status, http::status::request_header_fields_too_large);
}

TEST(HttpRequest, ABodyOverTheLimitIsRefusedFromItsLength) {
  const HttpParse p = parse_http_request("POST /api/v1/sessions HTTP/1.1\r\nContent-Length: " +
                                         std::to_string(kMaxHttpBodyBytes + 1) + "\r\n\r\n");
  ASSERT_EQ(p.state, HttpParse::State::kRefused);
  EXPECT_EQ(p.error.status, http::status::payload_too_large);
}

TEST(HttpRequest, ASmallBodyIsRead) {
  const HttpParse p = parse_http_request("POST /x HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc");
  ASSERT_EQ(p.state, HttpParse::State::kComplete);
  EXPECT_EQ(p.request.body(), "abc");
}

TEST(HttpRequest, GarbageIs400) {
  for (const char* garbage : {"\x16\x03\x01\x02\x01\xfc\x03\x03\r\n\r\n", "GET / HTTQ/1.1\r\n\r\n",
                              "GET / HTTP/1.1\r\nNo colon here\r\n\r\n"}) {
    const HttpParse p = parse_http_request(garbage);
    ASSERT_EQ(p.state, HttpParse::State::kRefused) << garbage;
    EXPECT_EQ(p.error.status, http::status::bad_request) << garbage;
  }
}

}  // namespace
}  // namespace vlp::server
