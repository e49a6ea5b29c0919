#pragma once
// Plain TCP: no encryption, no peer authentication. Only where a deployment
// chose it explicitly (a trusted network, a test that says so).
//
// Thread safety: see transport.h; try_write_now() is one non-blocking
// send(2) on the descriptor.

#include "transport/transport.h"

namespace vlp::transport {

class TcpTransport final : public Transport {
 public:
  explicit TcpTransport(boost::asio::ip::tcp::socket socket);

  Kind kind() const override { return Kind::kPlain; }
  boost::asio::ip::tcp::socket& socket() override { return socket_; }
  boost::asio::awaitable<boost::system::error_code> handshake() override;
  boost::asio::awaitable<IoResult> read_some(boost::asio::mutable_buffer into,
                                             boost::asio::cancellation_slot cancel) override;
  boost::asio::awaitable<IoResult> write(std::span<const boost::asio::const_buffer> buffers) override;
  std::optional<std::size_t> try_write_now(std::span<const std::uint8_t> bytes) override;
  void close() override;
  std::optional<TlsFailure> tls_failure(const boost::system::error_code&) const override { return std::nullopt; }
  std::string describe() const override { return "plain TCP"; }

 private:
  boost::asio::ip::tcp::socket socket_;
};

}  // namespace vlp::transport
