// AdminClient against a fake server in a thread of the test: encoding of
// requests, decoding of replies, and every way the other side can fail.
#include "admin/admin_client.h"

#include <array>
#include <chrono>
#include <functional>
#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "proto/conversions.h"
#include "proto/framing.h"

namespace vlp::admin {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using ::testing::HasSubstr;

// Accepts one connection on 127.0.0.1 (port 0) and hands it to `handler`
// on its own thread.
class FakeServer {
 public:
  explicit FakeServer(std::function<void(tcp::socket&)> handler)
      : acceptor_(io_, tcp::endpoint(asio::ip::address_v4::loopback(), 0)) {
    thread_ = std::thread([this, handler = std::move(handler)] {
      tcp::socket socket(io_);
      boost::system::error_code ec;
      acceptor_.accept(socket, ec);
      if (!ec) handler(socket);
    });
  }
  ~FakeServer() { thread_.join(); }

  std::uint16_t port() const { return acceptor_.local_endpoint().port(); }

 private:
  asio::io_context io_;
  tcp::acceptor acceptor_;
  std::thread thread_;
};

// Reads one AdminRequest frame; false at EOF or on a bad frame.
bool read_request(tcp::socket& socket, v1::AdminRequest* request) {
  std::array<std::uint8_t, proto::kHeaderBytes> header{};
  boost::system::error_code ec;
  asio::read(socket, asio::buffer(header), ec);
  if (ec) return false;
  const proto::HeaderResult parsed = proto::parse_header(header, proto::kDefaultMaxBodyBytes);
  if (!parsed.ok || parsed.header.type != proto::MessageType::kAdminRequest) return false;
  std::vector<std::uint8_t> body(parsed.header.body_bytes);
  asio::read(socket, asio::buffer(body), ec);
  if (ec) return false;
  Expected<v1::AdminRequest> r = proto::parse<v1::AdminRequest>(body);
  if (!r.ok()) return false;
  *request = *r;
  return true;
}

void send(tcp::socket& socket, proto::MessageType type, const google::protobuf::MessageLite& message) {
  const std::vector<std::uint8_t> frame = proto::encode_frame(type, *proto::serialize(message));
  boost::system::error_code ec;
  asio::write(socket, asio::buffer(frame), ec);
}

void drain_until_eof(tcp::socket& socket) {
  std::array<char, 256> sink{};
  boost::system::error_code ec;
  while (!ec) socket.read_some(asio::buffer(sink), ec);
}

AdminClientOptions options_for(std::uint16_t port, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  AdminClientOptions o;
  o.endpoint = Endpoint{"127.0.0.1", port};
  o.token = "tok";
  o.timeout = timeout;
  o.plaintext = true;  // the fake server speaks plain TCP
  return o;
}

v1::AdminRequest stats_request() {
  v1::AdminRequest r;
  r.mutable_stats();
  return r;
}

TEST(AdminClient, SendsTokenAndIdsAndReadsRepliesOnOneConnection) {
  std::vector<v1::AdminRequest> seen;
  FakeServer server([&](tcp::socket& socket) {
    v1::AdminRequest request;
    while (read_request(socket, &request)) {
      seen.push_back(request);
      v1::AdminReply reply;
      reply.set_request_id(request.request_id());
      reply.set_result(v1::RESULT_CODE_OK);
      reply.mutable_stats()->set_frames_received(100 + request.request_id());
      send(socket, proto::MessageType::kAdminReply, reply);
    }
  });
  {
    auto client = AdminClient::create(options_for(server.port()));
    for (int i = 0; i < 2; ++i) {
      CallResult result = client->call(stats_request());
      ASSERT_TRUE(result.ok) << result.error.message;
      EXPECT_EQ(result.reply.result(), v1::RESULT_CODE_OK);
      EXPECT_EQ(result.reply.stats().frames_received(), 101u + static_cast<unsigned>(i));
    }
  }  // the client closes; the fake sees EOF and ends
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].credentials(), "tok");
  EXPECT_TRUE(seen[0].has_stats());
  EXPECT_NE(seen[0].request_id(), seen[1].request_id());
}

TEST(AdminClient, ALargeFirstRequestFollowsASmallOneThatCarriesTheToken) {
  // The server takes at most 64 KiB before it has accepted a credential
  // (docs/protocol.md): a map upload on a fresh connection goes second.
  std::vector<v1::AdminRequest> seen;
  FakeServer server([&](tcp::socket& socket) {
    v1::AdminRequest request;
    while (read_request(socket, &request)) {
      seen.push_back(request);
      v1::AdminReply reply;
      reply.set_request_id(request.request_id());
      reply.set_result(v1::RESULT_CODE_OK);
      send(socket, proto::MessageType::kAdminReply, reply);
    }
  });
  {
    auto client = AdminClient::create(options_for(server.port()));
    v1::AdminRequest put;
    v1::LedMap* map = put.mutable_map_put()->mutable_map();
    map->set_building("big");
    for (int i = 0; i < 20000; ++i) map->add_leds()->set_id(static_cast<std::uint32_t>(i + 1));
    ASSERT_GT(put.ByteSizeLong(), proto::kMaxBodyBytesBeforeHandshake);
    CallResult result = client->call(put);
    ASSERT_TRUE(result.ok) << result.error.message;
    EXPECT_EQ(result.reply.result(), v1::RESULT_CODE_OK);
    // Authenticated now: the next large one goes on its own.
    ASSERT_TRUE(client->call(put).ok);
  }
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_TRUE(seen[0].has_stats());
  EXPECT_EQ(seen[0].credentials(), "tok");
  EXPECT_TRUE(seen[1].has_map_put());
  EXPECT_TRUE(seen[2].has_map_put());
}

TEST(AdminClient, ARefusalIsAReplyNotAFailure) {
  FakeServer server([](tcp::socket& socket) {
    v1::AdminRequest request;
    if (!read_request(socket, &request)) return;
    v1::AdminReply reply;
    reply.set_request_id(request.request_id());
    reply.set_result(v1::RESULT_CODE_MAP_NOT_FOUND);
    reply.set_message("building 'x' has no map");
    send(socket, proto::MessageType::kAdminReply, reply);
    drain_until_eof(socket);
  });
  auto client = AdminClient::create(options_for(server.port()));
  CallResult result = client->call(stats_request());
  ASSERT_TRUE(result.ok);
  EXPECT_EQ(result.reply.result(), v1::RESULT_CODE_MAP_NOT_FOUND);
  EXPECT_EQ(result.reply.message(), "building 'x' has no map");
}

TEST(AdminClient, AnErrorMessageBecomesAReplyWithItsCode) {
  FakeServer server([](tcp::socket& socket) {
    v1::AdminRequest request;
    if (!read_request(socket, &request)) return;
    v1::Error error;
    error.set_code(v1::RESULT_CODE_MALFORMED_MESSAGE);
    error.set_message("AdminRequest did not parse");
    error.set_fatal(true);
    send(socket, proto::MessageType::kError, error);
  });
  auto client = AdminClient::create(options_for(server.port()));
  CallResult result = client->call(stats_request());
  ASSERT_TRUE(result.ok) << result.error.message;
  EXPECT_EQ(result.reply.result(), v1::RESULT_CODE_MALFORMED_MESSAGE);
  EXPECT_EQ(result.reply.message(), "AdminRequest did not parse");
}

TEST(AdminClient, ASilentServerTimesOutOnTime) {
  FakeServer server([](tcp::socket& socket) { drain_until_eof(socket); });
  auto client = AdminClient::create(options_for(server.port(), std::chrono::milliseconds(200)));
  const auto start = std::chrono::steady_clock::now();
  CallResult result = client->call(stats_request());
  const auto elapsed = std::chrono::steady_clock::now() - start;
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error.failure, TransportFailure::kTimeout);
  EXPECT_THAT(result.error.message, HasSubstr("127.0.0.1:"));
  EXPECT_GE(elapsed, std::chrono::milliseconds(190));
  EXPECT_LT(elapsed, std::chrono::seconds(3));
}

TEST(AdminClient, NobodyListeningIsConnectionFailed) {
  std::uint16_t port = 0;
  {
    asio::io_context io;
    tcp::acceptor probe(io, tcp::endpoint(asio::ip::address_v4::loopback(), 0));
    port = probe.local_endpoint().port();
  }  // closed again: nothing listens there now
  auto client = AdminClient::create(options_for(port));
  CallResult result = client->call(stats_request());
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error.failure, TransportFailure::kConnectionFailed);
  EXPECT_THAT(result.error.message, HasSubstr("cannot connect to 127.0.0.1:" + std::to_string(port)));
}

TEST(AdminClient, AServerThatHangsUpIsConnectionFailed) {
  FakeServer server([](tcp::socket& socket) {
    v1::AdminRequest request;
    (void)read_request(socket, &request);
  });  // returns: the socket closes without a reply
  auto client = AdminClient::create(options_for(server.port()));
  CallResult result = client->call(stats_request());
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error.failure, TransportFailure::kConnectionFailed);
  EXPECT_THAT(result.error.message, HasSubstr("closed the connection"));
}

TEST(AdminClient, SomethingElseOnThePortIsAProtocolError) {
  FakeServer server([](tcp::socket& socket) {
    const std::string http = "HTTP/1.1 400 Bad Request\r\n\r\n";
    boost::system::error_code ec;
    asio::write(socket, asio::buffer(http), ec);
    drain_until_eof(socket);
  });
  auto client = AdminClient::create(options_for(server.port()));
  CallResult result = client->call(stats_request());
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error.failure, TransportFailure::kProtocolError);
  EXPECT_THAT(result.error.message, HasSubstr("bad frame header"));
}

TEST(AdminClient, AnOversizedReplyIsRefusedBeforeAllocating) {
  FakeServer server([](tcp::socket& socket) {
    v1::AdminRequest request;
    if (!read_request(socket, &request)) return;
    // A header claiming 4 GiB - 1: the client must refuse from the header.
    const std::array<std::uint8_t, proto::kHeaderBytes> header = {'V', 'L', 1, 13, 0xFF, 0xFF, 0xFF, 0xFF};
    boost::system::error_code ec;
    asio::write(socket, asio::buffer(header), ec);
    drain_until_eof(socket);
  });
  auto client = AdminClient::create(options_for(server.port()));
  CallResult result = client->call(stats_request());
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error.failure, TransportFailure::kProtocolError);
}

TEST(AdminClient, AReplyToAnotherRequestIsAProtocolError) {
  FakeServer server([](tcp::socket& socket) {
    v1::AdminRequest request;
    if (!read_request(socket, &request)) return;
    v1::AdminReply reply;
    reply.set_request_id(request.request_id() + 1000);
    reply.set_result(v1::RESULT_CODE_OK);
    send(socket, proto::MessageType::kAdminReply, reply);
    drain_until_eof(socket);
  });
  auto client = AdminClient::create(options_for(server.port()));
  CallResult result = client->call(stats_request());
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error.failure, TransportFailure::kProtocolError);
  EXPECT_THAT(result.error.message, HasSubstr("expected"));
}

}  // namespace
}  // namespace vlp::admin
