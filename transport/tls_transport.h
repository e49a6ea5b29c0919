#pragma once
// TLS 1.3 over TCP (OpenSSL), server or client side. A client verifies the
// server's certificate against its context's CAs and the server name
// (subjectAltName, DNS name or IP address) and sends the name as SNI.
//
// OpenSSL reads and writes the socket itself (a socket BIO of ours,
// non-blocking, MSG_NOSIGNAL), and the coroutines wait for the socket's
// readiness only when OpenSSL asks for it. So one read_some() returns every
// record already arrived, up to the caller's buffer, in one resumption:
// with Asio's TLS stream each record cost an asynchronous operation of its
// own (its engine reads at most one record's worth per socket read), which
// at 20,000 frames a second over TLS was more than the I/O thread could do
// (docs/benchmarks.md, "TLS").
//
// Thread safety: see transport.h. try_write_now() is not available: the
// TLS state belongs to the transport's executor, so every write goes
// through write() there.

#include <memory>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <openssl/ssl.h>

#include "core/expected.h"
#include "transport/tls_context.h"
#include "transport/transport.h"

namespace vlp::transport {

// A TLS record carries at most 16 KiB; a batch of small messages is copied
// into one buffer of up to this many bytes so it leaves as a few records
// and one send, not one record and one send per message.
inline constexpr std::size_t kMaxCoalescedWriteBytes = 64 * 1024;
// OpenSSL's read buffer: with read-ahead one recv(2) takes up to this
// many bytes, several records, instead of one record (16 KiB) at a time.
// Released while empty (SSL_MODE_RELEASE_BUFFERS): idle connections hold none.
inline constexpr std::size_t kTlsReadAheadBytes = 64 * 1024;

class TlsTransport final : public Transport {
 public:
  // The server side of an accepted connection (if OpenSSL cannot make its
  // state, out of memory, handshake() fails with no_memory).
  static std::unique_ptr<TlsTransport> server(boost::asio::ip::tcp::socket socket,
                                              std::shared_ptr<TlsContext> context);
  // The client side: the server's certificate must carry `server_name`.
  static Expected<std::unique_ptr<TlsTransport>> client(boost::asio::ip::tcp::socket socket,
                                                        std::shared_ptr<TlsContext> context,
                                                        const std::string& server_name);
  ~TlsTransport() override;
  TlsTransport(const TlsTransport&) = delete;
  TlsTransport& operator=(const TlsTransport&) = delete;

  Kind kind() const override { return Kind::kTls; }
  boost::asio::ip::tcp::socket& socket() override { return socket_; }
  boost::asio::awaitable<boost::system::error_code> handshake() override;
  boost::asio::awaitable<IoResult> read_some(boost::asio::mutable_buffer into,
                                             boost::asio::cancellation_slot cancel) override;
  boost::asio::awaitable<IoResult> write(std::span<const boost::asio::const_buffer> buffers) override;
  std::optional<std::size_t> try_write_now(std::span<const std::uint8_t>) override { return std::nullopt; }
  void close() override;
  std::optional<TlsFailure> tls_failure(const boost::system::error_code& ec) const override;
  std::string describe() const override;

 private:
  TlsTransport(boost::asio::ip::tcp::socket socket, std::shared_ptr<TlsContext> context, bool client,
               std::string server_name);
  // All of [data, data + size) through SSL_write; `written` counts what went.
  boost::asio::awaitable<boost::system::error_code> write_all(const std::uint8_t* data, std::size_t size,
                                                              std::size_t& written);

  std::shared_ptr<TlsContext> context_;  // outlives ssl_
  boost::asio::ip::tcp::socket socket_;
  SSL* ssl_ = nullptr;  // owns its BIO, which reads and writes socket_
  bool client_;
  bool closed_ = false;  // after close() OpenSSL must not touch the descriptor (its number may be reused)
  std::string server_name_;  // client side: what the certificate must name
  std::vector<std::uint8_t> coalesced_;
};

}  // namespace vlp::transport
