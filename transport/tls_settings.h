#pragma once
// What a TLS listener or client is configured with: files and names only,
// so that configurations (the server's JSON, the SDK's ClientConfig,
// vlp-admin's flags) carry no Asio or OpenSSL type. tls_context.h turns
// them into contexts and says what is wrong with them.

#include <cstddef>
#include <string>

namespace vlp::transport {

// A PEM file larger than this is not a certificate, key or CA bundle we
// expect (the system CA bundle is ~200 KiB); it is refused before it is read.
inline constexpr std::size_t kMaxTlsFileBytes = 1u << 20;
// A peer's certificate chain may be at most this long (OpenSSL's own
// default is 100 KiB): a client presents it before any credential, so it
// gets the same bound as a body before the handshake.
inline constexpr std::size_t kMaxPeerCertificateChainBytes = 64 * 1024;

struct TlsServerSettings {
  std::string certificate_file;  // PEM: the server's certificate, then any intermediates
  std::string private_key_file;  // PEM: its private key (unencrypted)
  // PEM: the CA(s) client certificates must chain to. Empty: clients are
  // not asked for a certificate.
  std::string client_ca_file;
  // With client_ca_file: a client without a valid certificate is refused
  // in the TLS handshake. Without it, a certificate is asked for and
  // checked when presented, but not required.
  bool require_client_certificate = false;
};

struct TlsClientSettings {
  // PEM: the CA(s) the server's certificate must chain to. Required.
  std::string ca_file;
  // The name the server's certificate must carry (subjectAltName DNS name
  // or IP address), also sent as SNI when it is a DNS name. Empty: the
  // host of the endpoint connected to.
  std::string server_name;
  // Optional, together: a client certificate (PEM chain) and its key, for
  // a server that asks for one.
  std::string certificate_file;
  std::string private_key_file;
};

}  // namespace vlp::transport
