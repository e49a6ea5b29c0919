#pragma once
// The transport for a connection, chosen by whether a TLS context is given:
// the one place that decides between TLS and plain TCP, for the server's
// accepted connections and for every client.

#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>

#include "core/expected.h"
#include "transport/tls_context.h"
#include "transport/transport.h"

namespace vlp::transport {

// An accepted connection: TLS with `context`, plain TCP when it is null.
std::unique_ptr<Transport> make_server_transport(boost::asio::ip::tcp::socket socket,
                                                 std::shared_ptr<TlsContext> context);
// A client's connection (connected, or to be connected through
// socket()): TLS with `context`, verifying that the server's certificate
// names `server_name`; plain TCP when `context` is null.
Expected<std::unique_ptr<Transport>> make_client_transport(boost::asio::ip::tcp::socket socket,
                                                           std::shared_ptr<TlsContext> context,
                                                           const std::string& server_name);

}  // namespace vlp::transport
