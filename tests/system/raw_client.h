#pragma once
// A blocking client of the raw wire protocol for system tests: frames out,
// frames in, with read deadlines, and byte-level writes for hostile cases
// (a header alone, a body trickled a byte at a time). Over TLS (the test
// certificates, tests/system/test_tls.h) or plain TCP, through the same
// transport as the SDK (transport/transport.h). Not thread-safe.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "proto/result_codes.h"
#include "transport/make_transport.h"

namespace vlp::testing {

struct Received {
  proto::MessageType type = proto::MessageType::kError;
  std::string body;
};

struct RawClientOptions {
  std::shared_ptr<vlp::transport::TlsContext> tls;  // null: plain TCP
  std::string server_name = "localhost";       // what the server's certificate must name
  // > 0: a small socket receive buffer (set before connecting, so the
  // window starts small), for a client slow to read.
  int receive_buffer_bytes = 0;
};

class RawClient {
 public:
  explicit RawClient(std::uint16_t port, RawClientOptions options = {}) {
    auto made = vlp::transport::make_client_transport(boost::asio::ip::tcp::socket(io_), options.tls, options.server_name);
    if (!made) {
      ADD_FAILURE() << made.error().message;
      return;
    }
    transport_ = std::move(*made);
    boost::system::error_code ec;
    boost::asio::ip::tcp::socket& socket = transport_->socket();
    socket.open(boost::asio::ip::tcp::v4(), ec);
    if (!ec && options.receive_buffer_bytes > 0) {
      socket.set_option(boost::asio::socket_base::receive_buffer_size(options.receive_buffer_bytes), ec);
    }
    if (!ec) socket.connect({boost::asio::ip::address_v4::loopback(), port}, ec);
    if (!ec) socket.set_option(boost::asio::ip::tcp::no_delay(true), ec);  // small messages leave at once
    if (!ec) ec = run([this]() -> boost::asio::awaitable<boost::system::error_code> {
      co_return co_await transport_->handshake();
    });
    handshake_error_ = ec;
    connected_ = !ec;
  }
  ~RawClient() {
    if (!transport_) return;
    transport_->close();
    io_.restart();
    io_.run();  // the pending read completes (aborted) before the members go
  }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  bool connected() const { return connected_; }
  // Why connecting failed (TCP or the TLS handshake).
  boost::system::error_code handshake_error() const { return handshake_error_; }
  vlp::transport::Transport& transport() { return *transport_; }

  bool send_bytes(const std::vector<std::uint8_t>& bytes) {
    if (!transport_) return false;
    const boost::system::error_code ec = run([this, &bytes]() -> boost::asio::awaitable<boost::system::error_code> {
      const std::array<boost::asio::const_buffer, 1> buffers{boost::asio::buffer(bytes)};
      auto [e, n] = co_await transport_->write(buffers);
      co_return e;
    });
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
  void shutdown_send() {
    boost::system::error_code ec;
    if (transport_) transport_->socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ec);
  }

  // The next message, or nullopt on close, error or timeout (closed() tells).
  std::optional<Received> read(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    if (!fill(proto::kHeaderBytes, deadline)) return std::nullopt;
    std::array<std::uint8_t, proto::kHeaderBytes> header{};
    std::copy_n(inbox_.begin(), header.size(), header.begin());
    const proto::HeaderResult parsed = proto::parse_header(header, proto::kAbsoluteMaxBodyBytes);
    if (!parsed.ok) {
      ADD_FAILURE() << "server sent bad framing: " << parsed.error.message;
      return std::nullopt;
    }
    if (!fill(proto::kHeaderBytes + parsed.header.body_bytes, deadline)) return std::nullopt;
    Received r;
    r.type = parsed.header.type;
    r.body.assign(inbox_.begin() + proto::kHeaderBytes,
                  inbox_.begin() + static_cast<std::ptrdiff_t>(proto::kHeaderBytes + parsed.header.body_bytes));
    inbox_.erase(0, proto::kHeaderBytes + parsed.header.body_bytes);
    return r;
  }
  bool closed() const { return closed_; }
  // The error that ended the stream (end of file, a reset, a TLS alert).
  boost::system::error_code close_error() const { return close_error_; }

  // True if the server closes the connection within timeout, skipping
  // whatever it still sends.
  bool wait_closed(std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (!read(left) && closed_) return true;
    }
    return closed_;
  }

 private:
  // Runs a write or the handshake to its end (a server that stops reading
  // still takes a test's few bytes into its kernel buffer).
  template <typename Operation>
  boost::system::error_code run(Operation operation) {
    boost::system::error_code result;
    bool done = false;
    boost::asio::co_spawn(io_, operation(), [&](std::exception_ptr, boost::system::error_code ec) {
      result = ec;
      done = true;
    });
    while (!done) {
      io_.restart();
      io_.run_one();
    }
    return result;
  }

  // Until `need` bytes are buffered, the stream ends, or the deadline. A
  // read still pending at the deadline stays pending for the next call, so
  // a timeout loses no byte and leaves a TLS stream intact.
  bool fill(std::size_t need, std::chrono::steady_clock::time_point deadline) {
    while (inbox_.size() < need && !closed_ && transport_) {
      if (!read_pending_) {
        read_pending_ = true;
        boost::asio::co_spawn(io_, [this]() -> boost::asio::awaitable<void> {
          auto [ec, n] = co_await transport_->read_some(boost::asio::buffer(chunk_));
          read_pending_ = false;
          if (ec) {
            closed_ = true;
            close_error_ = ec;
            co_return;
          }
          inbox_.append(reinterpret_cast<const char*>(chunk_.data()), n);
        }, boost::asio::detached);
      }
      if (std::chrono::steady_clock::now() >= deadline) return false;
      io_.restart();
      io_.run_one_until(deadline);
    }
    return inbox_.size() >= need;
  }

  boost::asio::io_context io_;
  std::unique_ptr<vlp::transport::Transport> transport_;
  std::array<std::uint8_t, 64 * 1024> chunk_{};
  std::string inbox_;
  bool read_pending_ = false;
  bool connected_ = false;
  bool closed_ = false;
  boost::system::error_code handshake_error_;
  boost::system::error_code close_error_;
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

// Reads the next message, which must be an Error with `code` about frame `frame_id`.
inline ::testing::AssertionResult expect_frame_error(RawClient& client, v1::ResultCode code, bool fatal,
                                                     std::uint64_t frame_id) {
  const auto r = client.read();
  if (!r || r->type != proto::MessageType::kError) {
    return ::testing::AssertionFailure() << "expected Error " << proto::to_string(code) << ", got " << describe(r);
  }
  const auto e = parse_as<v1::Error>(*r);
  if (!e) return ::testing::AssertionFailure() << "Error body does not parse";
  if (e->code() != code || e->fatal() != fatal || e->frame_id() != frame_id) {
    return ::testing::AssertionFailure() << "expected " << proto::to_string(code) << (fatal ? " (fatal)" : "")
                                         << " for frame " << frame_id << ", got " << describe(r) << " for frame "
                                         << e->frame_id();
  }
  return ::testing::AssertionSuccess();
}

}  // namespace vlp::testing
