#include "transport/tls_transport.h"

#include <algorithm>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/bind_cancellation_slot.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ssl/error.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509v3.h>

namespace vlp::transport {
namespace {

namespace asio = boost::asio;
namespace ssl = asio::ssl;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

// The alerts a peer sends when it refuses the certificate we presented (or
// the lack of one).
bool is_certificate_alert(int reason) {
  switch (reason) {
    case SSL_R_TLSV13_ALERT_CERTIFICATE_REQUIRED:
    case SSL_R_SSLV3_ALERT_BAD_CERTIFICATE:
    case SSL_R_SSLV3_ALERT_UNSUPPORTED_CERTIFICATE:
    case SSL_R_SSLV3_ALERT_CERTIFICATE_REVOKED:
    case SSL_R_SSLV3_ALERT_CERTIFICATE_EXPIRED:
    case SSL_R_SSLV3_ALERT_CERTIFICATE_UNKNOWN:
    case SSL_R_TLSV1_ALERT_UNKNOWN_CA:
    case SSL_R_TLSV1_ALERT_ACCESS_DENIED: return true;
    default: return false;
  }
}

// Bytes that are no TLS record: the peer speaks something else.
bool is_not_tls(int reason) {
  return reason == SSL_R_WRONG_VERSION_NUMBER || reason == SSL_R_PACKET_LENGTH_TOO_LONG ||
         reason == SSL_R_HTTP_REQUEST ||
         reason == SSL_R_UNEXPECTED_EOF_WHILE_READING;
}

}  // namespace

TlsTransport::TlsTransport(asio::ip::tcp::socket socket, std::shared_ptr<TlsContext> context,
                           ssl::stream_base::handshake_type side, std::string server_name)
    : context_(std::move(context)),
      stream_(std::move(socket), *context_),
      side_(side),
      server_name_(std::move(server_name)) {}

std::unique_ptr<TlsTransport> TlsTransport::server(asio::ip::tcp::socket socket, std::shared_ptr<TlsContext> context) {
  return std::unique_ptr<TlsTransport>(
      new TlsTransport(std::move(socket), std::move(context), ssl::stream_base::server, std::string()));
}

Expected<std::unique_ptr<TlsTransport>> TlsTransport::client(asio::ip::tcp::socket socket,
                                                             std::shared_ptr<TlsContext> context,
                                                             const std::string& server_name) {
  if (server_name.empty()) return make_error(ErrorCode::kInvalidArgument, "TLS needs a server name to verify");
  std::unique_ptr<TlsTransport> transport(
      new TlsTransport(std::move(socket), std::move(context), ssl::stream_base::client, server_name));
  SSL* ssl = transport->stream_.native_handle();
  boost::system::error_code not_ip;
  asio::ip::make_address(server_name, not_ip);
  if (!not_ip) {
    // An IP address is matched against the certificate's IP entries; SNI
    // carries DNS names only (RFC 6066).
    if (X509_VERIFY_PARAM_set1_ip_asc(SSL_get0_param(ssl), server_name.c_str()) != 1) {
      return make_error(ErrorCode::kInvalidArgument, "server name '" + server_name + "' is not a usable IP address");
    }
  } else {
    SSL_set_hostflags(ssl, X509_CHECK_FLAG_NO_PARTIAL_WILDCARDS);
    // SSL_set_tlsext_host_name, without the macro's old-style cast.
    const long sni = SSL_ctrl(ssl, SSL_CTRL_SET_TLSEXT_HOSTNAME, TLSEXT_NAMETYPE_host_name,
                              const_cast<char*>(server_name.c_str()));
    if (SSL_set1_host(ssl, server_name.c_str()) != 1 || sni != 1) {
      return make_error(ErrorCode::kInvalidArgument, "server name '" + server_name + "' is not a usable host name");
    }
  }
  return transport;
}

asio::awaitable<boost::system::error_code> TlsTransport::handshake() {
  auto [ec] = co_await stream_.async_handshake(side_, kTuple);
  co_return ec;
}

asio::awaitable<IoResult> TlsTransport::read_some(asio::mutable_buffer into, asio::cancellation_slot cancel) {
  co_return co_await stream_.async_read_some(into, asio::bind_cancellation_slot(cancel, kTuple));
}

asio::awaitable<IoResult> TlsTransport::write(std::span<const asio::const_buffer> buffers) {
  // Asio's TLS stream writes only the first buffer of a sequence per
  // record: small messages are gathered first (see kMaxCoalescedWriteBytes).
  std::size_t total = 0;
  std::size_t written = 0;
  for (std::size_t i = 0; i < buffers.size();) {
    if (buffers[i].size() >= kMaxCoalescedWriteBytes) {
      auto [ec, n] = co_await asio::async_write(stream_, buffers[i], kTuple);
      written += n;
      if (ec) co_return IoResult{ec, written};
      total += buffers[i].size();
      ++i;
      continue;
    }
    coalesced_.clear();
    while (i < buffers.size() && buffers[i].size() < kMaxCoalescedWriteBytes &&
           coalesced_.size() + buffers[i].size() <= kMaxCoalescedWriteBytes) {
      const auto* bytes = static_cast<const std::uint8_t*>(buffers[i].data());
      coalesced_.insert(coalesced_.end(), bytes, bytes + buffers[i].size());
      ++i;
    }
    auto [ec, n] = co_await asio::async_write(stream_, asio::buffer(coalesced_), kTuple);
    written += n;
    if (ec) co_return IoResult{ec, written};
    total += coalesced_.size();
  }
  // A burst's buffer is not kept at its peak size for an idle connection.
  if (coalesced_.capacity() > 2 * kMaxCoalescedWriteBytes) coalesced_ = {};
  co_return IoResult{boost::system::error_code{}, total};
}

void TlsTransport::close() {
  boost::system::error_code ignored;
  stream_.next_layer().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  stream_.next_layer().close(ignored);
}

std::optional<TlsFailure> TlsTransport::tls_failure(const boost::system::error_code& ec) const {
  SSL* ssl = const_cast<ssl::stream<asio::ip::tcp::socket>&>(stream_).native_handle();
  const bool client_side = side_ == ssl::stream_base::client;
  const char* peer = client_side ? "the server" : "the client";
  // Our own verification of the peer's certificate comes first: it names
  // the reason (unknown CA, name mismatch, expired).
  // (OpenSSL keeps the result of a failed verification, not the
  // certificate that failed it.)
  const long verify = SSL_get_verify_result(ssl);
  if (verify != X509_V_OK) {
    std::string reason = std::string(peer) + "'s certificate was rejected: " + X509_verify_cert_error_string(verify);
    if (client_side && verify == X509_V_ERR_HOSTNAME_MISMATCH) reason += " (expected '" + server_name_ + "')";
    if (client_side && verify == X509_V_ERR_IP_ADDRESS_MISMATCH) reason += " (expected '" + server_name_ + "')";
    return TlsFailure{true, reason};
  }
  if (ec.category() != asio::error::get_ssl_category()) return std::nullopt;
  const int reason_code = ERR_GET_REASON(static_cast<unsigned long>(ec.value()));
  const char* text = ERR_reason_error_string(static_cast<unsigned long>(ec.value()));
  const std::string said = text != nullptr ? text : ec.message();
  if (reason_code == SSL_R_CERTIFICATE_VERIFY_FAILED || reason_code == SSL_R_PEER_DID_NOT_RETURN_A_CERTIFICATE) {
    return TlsFailure{true, std::string(peer) + "'s certificate was rejected: " + said};
  }
  if (is_certificate_alert(reason_code)) {
    return TlsFailure{true, std::string(peer) + " refused " + (client_side ? "this client's" : "the server's") +
                                " certificate: " + said};
  }
  if (is_not_tls(reason_code)) {
    return TlsFailure{false, std::string(peer) + " does not speak TLS 1.3 (" + said +
                                 (client_side ? "); is it a plain-TCP server?" : ")")};
  }
  return TlsFailure{false, "TLS: " + said};
}

std::string TlsTransport::describe() const {
  SSL* ssl = const_cast<ssl::stream<asio::ip::tcp::socket>&>(stream_).native_handle();
  const SSL_CIPHER* cipher = SSL_get_current_cipher(ssl);
  return std::string(SSL_get_version(ssl)) + " " + (cipher != nullptr ? SSL_CIPHER_get_name(cipher) : "(no cipher yet)");
}

}  // namespace vlp::transport
