#include "admin/admin_client.h"

#include <array>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/use_awaitable.hpp>

#include "proto/conversions.h"
#include "proto/framing.h"
#include "transport/make_transport.h"

namespace vlp::admin {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

CallResult failed(TransportFailure failure, std::string message) {
  CallResult result;
  result.error = CallError{failure, std::move(message)};
  return result;
}

}  // namespace

const char* to_string(TransportFailure failure) {
  switch (failure) {
    case TransportFailure::kConnectionFailed: return "connection failed";
    case TransportFailure::kTimeout: return "timed out";
    case TransportFailure::kProtocolError: return "protocol error";
    case TransportFailure::kTlsFailed: return "TLS failed";
    case TransportFailure::kCertificateRejected: return "certificate rejected";
  }
  return "unknown transport failure";
}

// Blocking operations with deadlines, the way Asio's blocking_tcp_client
// example does it: start the asynchronous operation, run the io_context
// until the deadline, and on expiry close the connection, which completes
// the operation with operation_aborted.
struct AdminClient::Connection {
  asio::io_context io;
  std::unique_ptr<transport::Transport> stream;
  std::string peer;

  // Runs `operation` until it finishes or the deadline passes; its result,
  // or nullopt on expiry.
  template <typename T>
  std::optional<T> run(asio::awaitable<T> operation, Clock::time_point deadline) {
    std::optional<T> result;
    bool done = false;
    asio::co_spawn(io, std::move(operation), [&](std::exception_ptr error, T value) {
      if (!error) result = std::move(value);
      done = true;
    });
    io.restart();
    while (!done && Clock::now() < deadline) {
      io.run_one_until(deadline);
      if (io.stopped()) io.restart();
    }
    const bool in_time = done;
    if (!in_time && stream) stream->close();
    io.restart();
    io.run();  // let the aborted operation finish before its captures go away
    if (!in_time) return std::nullopt;
    return result;
  }

  // A TLS refusal, with its reason, else a connection failure.
  CallError failed_read(const boost::system::error_code& ec, const std::string& what) const {
    if (std::optional<transport::TlsFailure> tls = stream->tls_failure(ec)) {
      return CallError{tls->certificate ? TransportFailure::kCertificateRejected : TransportFailure::kTlsFailed,
                       what + ": " + tls->reason};
    }
    if (transport::is_end_of_stream(ec)) return CallError{TransportFailure::kConnectionFailed, peer + " closed the connection"};
    return CallError{TransportFailure::kConnectionFailed, what + " failed: " + ec.message()};
  }

  std::optional<CallError> connect(const AdminClientOptions& options, Clock::time_point deadline) {
    const Endpoint& endpoint = options.endpoint;
    peer = to_string(endpoint);
    std::shared_ptr<transport::TlsContext> context;
    if (!options.plaintext) {
      Expected<std::shared_ptr<transport::TlsContext>> made = transport::make_client_context(options.tls, transport::kClientFlagNames);
      if (!made) return CallError{TransportFailure::kTlsFailed, made.error().message};
      context = std::move(*made);
    }
    const std::string server_name = options.tls.server_name.empty() ? endpoint.host : options.tls.server_name;
    Expected<std::unique_ptr<transport::Transport>> made =
        transport::make_client_transport(tcp::socket(io), std::move(context), server_name);
    if (!made) return CallError{TransportFailure::kTlsFailed, made.error().message};
    stream = std::move(*made);
    std::string step = "resolving " + peer;  // what timed out, if anything
    const auto steps = [&]() -> asio::awaitable<std::optional<CallError>> {
      tcp::resolver resolver(io);
      auto [resolve_error, results] = co_await resolver.async_resolve(endpoint.host, std::to_string(endpoint.port), kTuple);
      if (resolve_error) {
        co_return CallError{TransportFailure::kConnectionFailed, "cannot resolve " + peer + ": " + resolve_error.message()};
      }
      step = "connecting to " + peer;
      auto [connect_error, ignored_endpoint] = co_await asio::async_connect(stream->socket(), results, kTuple);
      if (connect_error) {
        co_return CallError{TransportFailure::kConnectionFailed, "cannot connect to " + peer + ": " + connect_error.message()};
      }
      boost::system::error_code ignored;
      stream->socket().set_option(tcp::no_delay(true), ignored);  // small requests; no reason to wait for more
      step = "the TLS handshake with " + peer;
      if (const boost::system::error_code tls_error = co_await stream->handshake()) {
        co_return failed_read(tls_error, "the TLS handshake with " + peer);
      }
      co_return std::nullopt;
    };
    std::optional<std::optional<CallError>> outcome = run(steps(), deadline);
    if (!outcome) return CallError{TransportFailure::kTimeout, step + " timed out"};
    return *outcome;
  }

  std::optional<CallError> write(const std::vector<std::uint8_t>& bytes, Clock::time_point deadline) {
    const auto send = [&]() -> asio::awaitable<boost::system::error_code> {
      const std::array<asio::const_buffer, 1> buffers{asio::buffer(bytes)};
      auto [ec, n] = co_await stream->write(buffers);
      co_return ec;
    };
    std::optional<boost::system::error_code> ec = run(send(), deadline);
    if (!ec) return CallError{TransportFailure::kTimeout, "sending to " + peer + " timed out"};
    if (*ec) return CallError{TransportFailure::kConnectionFailed, "sending to " + peer + " failed: " + ec->message()};
    return std::nullopt;
  }

  std::optional<CallError> read_exactly(std::uint8_t* data, std::size_t size, Clock::time_point deadline) {
    const auto receive = [&]() -> asio::awaitable<boost::system::error_code> {
      for (std::size_t have = 0; have < size;) {
        auto [ec, n] = co_await stream->read_some(asio::buffer(data + have, size - have));
        if (ec) co_return ec;
        have += n;
      }
      co_return boost::system::error_code{};
    };
    std::optional<boost::system::error_code> ec = run(receive(), deadline);
    if (!ec) return CallError{TransportFailure::kTimeout, "no reply from " + peer + " within the timeout"};
    if (*ec) return failed_read(*ec, "reading from " + peer);
    return std::nullopt;
  }

  struct Message {
    proto::MessageType type;
    std::vector<std::uint8_t> body;
  };

  // One frame: the header is checked in full before the body is allocated.
  std::variant<Message, CallError> read_message(Clock::time_point deadline) {
    std::array<std::uint8_t, proto::kHeaderBytes> header_bytes{};
    if (auto e = read_exactly(header_bytes.data(), header_bytes.size(), deadline)) return *e;
    const proto::HeaderResult header = proto::parse_header(header_bytes, kMaxReplyBodyBytes);
    if (!header.ok) {
      return CallError{TransportFailure::kProtocolError,
                       peer + " sent a bad frame header: " + header.error.message + " (is it a vlp-server?)"};
    }
    Message message{header.header.type, std::vector<std::uint8_t>(header.header.body_bytes)};
    if (auto e = read_exactly(message.body.data(), message.body.size(), deadline)) return *e;
    return message;
  }
};

AdminClient::AdminClient(AdminClientOptions options) : options_(std::move(options)) {}
AdminClient::~AdminClient() = default;

std::unique_ptr<AdminClient> AdminClient::create(AdminClientOptions options) {
  return std::unique_ptr<AdminClient>(new AdminClient(std::move(options)));
}

CallResult AdminClient::call(v1::AdminRequest request) {
  const Clock::time_point deadline = Clock::now() + options_.timeout;
  if (!connection_) {
    auto connection = std::make_unique<Connection>();
    if (auto e = connection->connect(options_, deadline)) return failed(e->failure, e->message);
    connection_ = std::move(connection);
    authenticated_ = false;
  }
  const std::uint64_t id = next_request_id_++;
  request.set_request_id(id);
  request.set_credentials(options_.token);

  Expected<std::string> body = proto::serialize(request);
  if (!body.ok()) return failed(TransportFailure::kProtocolError, body.error().message);
  if (!authenticated_ && body->size() > proto::kMaxBodyBytesBeforeHandshake) {
    // The server takes at most 64 KiB before a credential is accepted: a
    // large request (a map upload) follows a small one (stats, which every
    // admin role may read) that carries the credential. A refusal of that
    // one is the answer to this.
    v1::AdminRequest first;
    first.mutable_stats();
    CallResult authenticated = call(std::move(first));
    if (!authenticated.ok || authenticated.reply.result() != v1::RESULT_CODE_OK) return authenticated;
  }
  // Whatever goes wrong from here leaves the stream in an unknown state:
  // drop the connection, so a later call starts clean.
  auto drop = [this](CallError error) {
    connection_.reset();
    return failed(error.failure, std::move(error.message));
  };
  if (auto e = connection_->write(proto::encode_frame(proto::MessageType::kAdminRequest, *body), deadline)) {
    return drop(*e);
  }

  for (;;) {
    auto read = connection_->read_message(deadline);
    if (auto* e = std::get_if<CallError>(&read)) return drop(*e);
    auto& message = std::get<Connection::Message>(read);
    const std::string& peer = connection_->peer;
    if (message.type == proto::MessageType::kPing) continue;  // liveness; nothing to answer for an admin tool
    if (message.type == proto::MessageType::kError) {
      Expected<v1::Error> error = proto::parse<v1::Error>(message.body);
      if (!error.ok()) return drop({TransportFailure::kProtocolError, peer + ": " + error.error().message});
      if (error->fatal()) connection_.reset();  // the server closes after a fatal Error
      CallResult result;
      result.ok = true;
      result.reply.set_request_id(id);
      result.reply.set_result(error->code());
      result.reply.set_message(error->message());
      return result;
    }
    if (message.type != proto::MessageType::kAdminReply) {
      return drop({TransportFailure::kProtocolError,
                   peer + " answered with a " + proto::to_string(message.type) + " message, not an AdminReply"});
    }
    Expected<v1::AdminReply> reply = proto::parse<v1::AdminReply>(message.body);
    if (!reply.ok()) return drop({TransportFailure::kProtocolError, peer + ": " + reply.error().message});
    if (reply->request_id() != id) {
      return drop({TransportFailure::kProtocolError, peer + " answered request " + std::to_string(reply->request_id()) +
                                                         ", expected " + std::to_string(id)});
    }
    CallResult result;
    result.ok = true;
    result.reply = std::move(reply.value());
    if (result.reply.result() == v1::RESULT_CODE_OK) authenticated_ = true;
    return result;
  }
}

}  // namespace vlp::admin
