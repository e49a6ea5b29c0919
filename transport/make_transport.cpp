#include "transport/make_transport.h"

#include "transport/tcp_transport.h"
#include "transport/tls_transport.h"

namespace vlp::transport {

std::unique_ptr<Transport> make_server_transport(boost::asio::ip::tcp::socket socket,
                                                 std::shared_ptr<TlsContext> context) {
  if (!context) return std::make_unique<TcpTransport>(std::move(socket));
  return TlsTransport::server(std::move(socket), std::move(context));
}

Expected<std::unique_ptr<Transport>> make_client_transport(boost::asio::ip::tcp::socket socket,
                                                           std::shared_ptr<TlsContext> context,
                                                           const std::string& server_name) {
  if (!context) return std::unique_ptr<Transport>(std::make_unique<TcpTransport>(std::move(socket)));
  Expected<std::unique_ptr<TlsTransport>> tls = TlsTransport::client(std::move(socket), std::move(context), server_name);
  if (!tls) return tls.error();
  return std::unique_ptr<Transport>(std::move(*tls));
}

}  // namespace vlp::transport
