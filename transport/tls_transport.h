#pragma once
// TLS 1.3 over TCP (Boost.Asio SSL on OpenSSL), server or client side. A
// client verifies the server's certificate against its context's CAs and
// the server name (subjectAltName, DNS name or IP address) and sends the
// name as SNI.
//
// Thread safety: see transport.h. try_write_now() is not available: the
// TLS stream's state belongs to its executor, so every write goes through
// write() there.

#include <memory>
#include <vector>

#include <boost/asio/ssl/stream.hpp>

#include "core/expected.h"
#include "transport/tls_context.h"
#include "transport/transport.h"

namespace vlp::transport {

// A TLS record carries at most 16 KiB; a batch of small messages is copied
// into one buffer of up to this many bytes so it leaves as a few records
// and one send, not one record and one send per message.
inline constexpr std::size_t kMaxCoalescedWriteBytes = 64 * 1024;

class TlsTransport final : public Transport {
 public:
  // The server side of an accepted connection.
  static std::unique_ptr<TlsTransport> server(boost::asio::ip::tcp::socket socket,
                                              std::shared_ptr<TlsContext> context);
  // The client side: the server's certificate must carry `server_name`.
  static Expected<std::unique_ptr<TlsTransport>> client(boost::asio::ip::tcp::socket socket,
                                                        std::shared_ptr<TlsContext> context,
                                                        const std::string& server_name);

  Kind kind() const override { return Kind::kTls; }
  boost::asio::ip::tcp::socket& socket() override { return stream_.next_layer(); }
  boost::asio::awaitable<boost::system::error_code> handshake() override;
  boost::asio::awaitable<IoResult> read_some(boost::asio::mutable_buffer into,
                                             boost::asio::cancellation_slot cancel) override;
  boost::asio::awaitable<IoResult> write(std::span<const boost::asio::const_buffer> buffers) override;
  std::optional<std::size_t> try_write_now(std::span<const std::uint8_t>) override { return std::nullopt; }
  void close() override;
  std::optional<TlsFailure> tls_failure(const boost::system::error_code& ec) const override;
  std::string describe() const override;

 private:
  TlsTransport(boost::asio::ip::tcp::socket socket, std::shared_ptr<TlsContext> context,
               boost::asio::ssl::stream_base::handshake_type side, std::string server_name);

  std::shared_ptr<TlsContext> context_;  // outlives the stream's SSL object
  boost::asio::ssl::stream<boost::asio::ip::tcp::socket> stream_;
  boost::asio::ssl::stream_base::handshake_type side_;
  std::string server_name_;  // client side: what the certificate must name
  std::vector<std::uint8_t> coalesced_;
};

}  // namespace vlp::transport
