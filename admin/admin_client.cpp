#include "admin/admin_client.h"

#include <array>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>

#include "proto/conversions.h"
#include "proto/framing.h"

namespace vlp::admin {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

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
  }
  return "unknown transport failure";
}

// Blocking operations with deadlines, the way Asio's blocking_tcp_client
// example does it: start the asynchronous operation, run the io_context
// until the deadline, and on expiry close the socket, which completes the
// operation with operation_aborted.
struct AdminClient::Connection {
  asio::io_context io;
  tcp::socket socket{io};
  std::string peer;

  // Runs until `done` or the deadline; true if done in time.
  bool run_until(Clock::time_point deadline, const bool& done) {
    io.restart();
    while (!done && Clock::now() < deadline) {
      io.run_one_until(deadline);
      if (io.stopped()) io.restart();
    }
    if (done) return true;
    boost::system::error_code ignored;
    socket.close(ignored);
    io.restart();
    io.run();  // let the aborted handler run before its captures go away
    return false;
  }

  std::optional<CallError> connect(const Endpoint& endpoint, Clock::time_point deadline) {
    peer = to_string(endpoint);
    tcp::resolver resolver(io);
    bool done = false;
    boost::system::error_code ec;
    tcp::resolver::results_type results;
    resolver.async_resolve(endpoint.host, std::to_string(endpoint.port),
                           [&](const boost::system::error_code& e, tcp::resolver::results_type r) {
                             ec = e;
                             results = std::move(r);
                             done = true;
                           });
    if (!run_until(deadline, done)) {
      resolver.cancel();
      io.restart();
      io.run();
      return CallError{TransportFailure::kTimeout, "resolving " + peer + " timed out"};
    }
    if (ec) return CallError{TransportFailure::kConnectionFailed, "cannot resolve " + peer + ": " + ec.message()};
    done = false;
    asio::async_connect(socket, results, [&](const boost::system::error_code& e, const tcp::endpoint&) {
      ec = e;
      done = true;
    });
    if (!run_until(deadline, done)) {
      return CallError{TransportFailure::kTimeout, "connecting to " + peer + " timed out"};
    }
    if (ec) return CallError{TransportFailure::kConnectionFailed, "cannot connect to " + peer + ": " + ec.message()};
    socket.set_option(tcp::no_delay(true), ec);  // small requests; no reason to wait for more
    return std::nullopt;
  }

  std::optional<CallError> write(const std::vector<std::uint8_t>& bytes, Clock::time_point deadline) {
    bool done = false;
    boost::system::error_code ec;
    asio::async_write(socket, asio::buffer(bytes), [&](const boost::system::error_code& e, std::size_t) {
      ec = e;
      done = true;
    });
    if (!run_until(deadline, done)) {
      return CallError{TransportFailure::kTimeout, "sending to " + peer + " timed out"};
    }
    if (ec) return CallError{TransportFailure::kConnectionFailed, "sending to " + peer + " failed: " + ec.message()};
    return std::nullopt;
  }

  std::optional<CallError> read_exactly(std::uint8_t* data, std::size_t size, Clock::time_point deadline) {
    bool done = false;
    boost::system::error_code ec;
    asio::async_read(socket, asio::buffer(data, size), [&](const boost::system::error_code& e, std::size_t) {
      ec = e;
      done = true;
    });
    if (!run_until(deadline, done)) {
      return CallError{TransportFailure::kTimeout, "no reply from " + peer + " within the timeout"};
    }
    if (ec == asio::error::eof) {
      return CallError{TransportFailure::kConnectionFailed, peer + " closed the connection"};
    }
    if (ec) return CallError{TransportFailure::kConnectionFailed, "reading from " + peer + " failed: " + ec.message()};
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
    if (auto e = connection->connect(options_.endpoint, deadline)) return failed(e->failure, e->message);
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
