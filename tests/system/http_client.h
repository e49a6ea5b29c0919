#pragma once
// A blocking HTTP/1.1 client for system tests: raw bytes out (so a test can
// send what no browser would: headers a byte at a time, 16 KiB of them),
// one response in, parsed by Beast, with a deadline. Not thread-safe.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <ostream>  // before Beast: Boost 1.81's string_view.hpp needs it
#include <string>
#include <string_view>

#include <boost/asio/buffer.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>

namespace vlp::testing {

struct HttpAnswer {
  unsigned status = 0;
  boost::beast::http::response<boost::beast::http::string_body> message;
  std::string header(boost::beast::http::field f) const { return std::string(message[f]); }
  const std::string& body() const { return message.body(); }
};

class HttpClient {
 public:
  explicit HttpClient(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~HttpClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  HttpClient(const HttpClient&) = delete;
  HttpClient& operator=(const HttpClient&) = delete;

  bool connected() const { return fd_ >= 0; }
  bool closed() const { return closed_; }

  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }

  // "GET target HTTP/1.1" with Host, and the token as a Bearer credential.
  bool send_get(std::string_view target, std::string_view token = {}, std::string_view method = "GET",
                std::string_view extra_headers = {}) {
    std::string request = std::string(method) + " " + std::string(target) + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    if (!token.empty()) request += "Authorization: Bearer " + std::string(token) + "\r\n";
    request += std::string(extra_headers) + "\r\n";
    return send(request);
  }

  // The next response, or nullopt on close, garbage or timeout.
  std::optional<HttpAnswer> read(std::chrono::milliseconds timeout = std::chrono::seconds(10), bool head = false) {
    namespace http = boost::beast::http;
    http::response_parser<http::string_body> parser;
    parser.eager(true);
    parser.skip(head);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!parser.is_done()) {
      if (!pending_.empty()) {
        boost::beast::error_code ec;
        const std::size_t used = parser.put(boost::asio::buffer(pending_.data(), pending_.size()), ec);
        pending_.erase(0, used);
        if (ec && ec != http::error::need_more) return std::nullopt;
        if (parser.is_done()) break;
        if (used > 0 && !pending_.empty()) continue;
      }
      if (!fill(deadline)) {
        if (closed_ && parser.is_header_done() && !parser.is_done()) {
          boost::beast::error_code ec;
          parser.put_eof(ec);
          if (!ec) break;
        }
        return std::nullopt;
      }
    }
    HttpAnswer answer;
    answer.message = parser.release();
    answer.status = answer.message.result_int();
    return answer;
  }

  // True once the server closed (or reset) the connection within `timeout`;
  // whatever it sent before is read and dropped.
  bool wait_closed(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!closed_ && fill(deadline)) pending_.clear();
    return closed_;
  }

 private:
  bool fill(std::chrono::steady_clock::time_point deadline) {
    if (closed_) return false;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
    char buffer[16384];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n <= 0) {
      closed_ = true;
      return false;
    }
    pending_.append(buffer, static_cast<std::size_t>(n));
    return true;
  }

  int fd_ = -1;
  bool closed_ = false;
  std::string pending_;
};

// One request on a fresh connection.
inline std::optional<HttpAnswer> http_get(std::uint16_t port, std::string_view target, std::string_view token = {}) {
  HttpClient client(port);
  if (!client.connected() || !client.send_get(target, token)) return std::nullopt;
  return client.read();
}

}  // namespace vlp::testing
