#pragma once
// TLS contexts made from settings (tls_settings.h), TLS 1.3 only. Every
// file is checked before OpenSSL reads it (exists, a regular file, at most
// kMaxTlsFileBytes, readable), then parsed; a key that does not belong to
// its certificate is refused. Errors name the setting, the file and the
// reason, so that vlp-server can refuse to start with a message an operator
// can act on.
//
// Thread safety: a context is made once and then shared read-only by every
// connection (OpenSSL contexts are safe for that).

#include <memory>
#include <string>

#include <boost/asio/ssl/context.hpp>

#include "core/expected.h"
#include "transport/tls_settings.h"

namespace vlp::transport {

using TlsContext = boost::asio::ssl::context;

// Errors name the server's settings by their JSON keys ("tls.certificate_file").
Expected<std::shared_ptr<TlsContext>> make_server_context(const TlsServerSettings& settings);

// How a client's errors name its settings: ClientConfig's fields by
// default, vlp-admin's flags with kClientFlagNames.
struct ClientSettingNames {
  std::string ca_file = "tls.ca_file";
  std::string certificate_file = "tls.certificate_file";
  std::string private_key_file = "tls.private_key_file";
};
inline const ClientSettingNames kClientFlagNames{"--ca-file", "--client-certificate", "--client-key"};

Expected<std::shared_ptr<TlsContext>> make_client_context(const TlsClientSettings& settings,
                                                          const ClientSettingNames& names = {});

// The newest OpenSSL error on this thread as text, e.g. "no certificate or
// crl found" (and clears the queue); `fallback` if there is none.
std::string take_openssl_error(const std::string& fallback);

}  // namespace vlp::transport
