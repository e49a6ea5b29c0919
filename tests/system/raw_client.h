#pragma once
// A blocking client of the raw wire protocol for system tests: frames out,
// frames in, with read deadlines, and byte-level writes for hostile cases
// (a header alone, a body trickled a byte at a time). Not thread-safe.
//
// (server_system_test.cpp keeps its own copy of the first half of this
// class; the session-layer work merges both into one fake peer in
// tests/testing/.)

#include <poll.h>
#include <sys/socket.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "proto/result_codes.h"

namespace vlp::testing {

struct Received {
  proto::MessageType type = proto::MessageType::kError;
  std::string body;
};

class RawClient {
 public:
  explicit RawClient(std::uint16_t port) : socket_(io_) {
    boost::system::error_code ec;
    socket_.connect({boost::asio::ip::address_v4::loopback(), port}, ec);
    connected_ = !ec;
  }
  bool connected() const { return connected_; }

  bool send_bytes(const std::vector<std::uint8_t>& bytes) {
    boost::system::error_code ec;
    boost::asio::write(socket_, boost::asio::buffer(bytes), ec);
    return !ec;
  }
  bool send_raw(proto::MessageType type, std::string_view body) { return send_bytes(proto::encode_frame(type, body)); }
  bool send(proto::MessageType type, const google::protobuf::MessageLite& message) {
    return send_raw(type, message.SerializeAsString());
  }
  // A header announcing `body_bytes` of `type`, and nothing else.
  bool send_header(proto::MessageType type, std::uint32_t body_bytes) {
    std::vector<std::uint8_t> h = {proto::kMagic0, proto::kMagic1, proto::kProtocolVersion,
                                   static_cast<std::uint8_t>(type),
                                   static_cast<std::uint8_t>(body_bytes >> 24), static_cast<std::uint8_t>(body_bytes >> 16),
                                   static_cast<std::uint8_t>(body_bytes >> 8), static_cast<std::uint8_t>(body_bytes)};
    return send_bytes(h);
  }

  // The next message, or nullopt on close, error or timeout (closed() tells).
  std::optional<Received> read(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::array<std::uint8_t, proto::kHeaderBytes> header{};
    if (!read_exact(header.data(), header.size(), deadline)) return std::nullopt;
    const proto::HeaderResult parsed = proto::parse_header(header, proto::kAbsoluteMaxBodyBytes);
    if (!parsed.ok) {
      ADD_FAILURE() << "server sent bad framing: " << parsed.error.message;
      return std::nullopt;
    }
    Received r;
    r.type = parsed.header.type;
    r.body.resize(parsed.header.body_bytes);
    if (!read_exact(reinterpret_cast<std::uint8_t*>(r.body.data()), r.body.size(), deadline)) return std::nullopt;
    return r;
  }
  bool closed() const { return closed_; }

  // True if the server closes the connection within timeout, skipping
  // whatever it still sends.
  bool wait_closed(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (!read(left) && closed_) return true;
    }
    return closed_;
  }

 private:
  bool read_exact(std::uint8_t* out, std::size_t n, std::chrono::steady_clock::time_point deadline) {
    std::size_t got = 0;
    while (got < n) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{socket_.native_handle(), POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
      if (ready <= 0) return false;
      boost::system::error_code ec;
      const std::size_t k = socket_.read_some(boost::asio::buffer(out + got, n - got), ec);
      if (ec) {
        closed_ = true;
        return false;
      }
      got += k;
    }
    return true;
  }

  boost::asio::io_context io_;
  boost::asio::ip::tcp::socket socket_;
  bool connected_ = false;
  bool closed_ = false;
};

template <typename Message>
std::optional<Message> parse_as(const Received& r) {
  auto parsed = proto::parse<Message>({reinterpret_cast<const std::uint8_t*>(r.body.data()), r.body.size()});
  if (!parsed.ok()) return std::nullopt;
  return std::move(*parsed);
}

inline std::string describe(const std::optional<Received>& r) {
  if (!r) return "nothing (closed or timed out)";
  std::string s = proto::to_string(r->type);
  if (r->type == proto::MessageType::kError) {
    if (auto e = parse_as<v1::Error>(*r)) {
      s += " " + proto::to_string(e->code()) + (e->fatal() ? " (fatal)" : "") + ": " + e->message();
    }
  } else if (r->type == proto::MessageType::kAdminReply) {
    if (auto a = parse_as<v1::AdminReply>(*r)) s += " " + proto::to_string(a->result()) + ": " + a->message();
  } else if (r->type == proto::MessageType::kHelloReply) {
    if (auto h = parse_as<v1::HelloReply>(*r)) s += " " + proto::to_string(h->result()) + ": " + h->message();
  }
  return s;
}

// Reads the next message, which must be an Error with `code`.
inline ::testing::AssertionResult expect_error(RawClient& client, v1::ResultCode code, bool fatal,
                                               std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto r = client.read(timeout);
  if (!r || r->type != proto::MessageType::kError) {
    return ::testing::AssertionFailure() << "expected Error " << proto::to_string(code) << ", got " << describe(r);
  }
  const auto e = parse_as<v1::Error>(*r);
  if (!e) return ::testing::AssertionFailure() << "Error body does not parse";
  if (e->code() != code || e->fatal() != fatal) {
    return ::testing::AssertionFailure() << "expected " << proto::to_string(code) << (fatal ? " (fatal)" : "")
                                         << ", got " << describe(r);
  }
  return ::testing::AssertionSuccess();
}

}  // namespace vlp::testing
