#pragma once
// The TLS set-up of the system tests: the certificates that
// scripts/make-test-certificates.sh makes into the build tree at build time
// (tests/CMakeLists.txt, VLP_TEST_CERTIFICATES_DIR), a server config that
// uses them, and the client side that trusts their CA.

#include <memory>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "server/server_config.h"
#include "tests/system/raw_client.h"
#include "transport/tls_context.h"

namespace vlp::testing {

inline std::string test_certificate(std::string_view name) {
  return std::string(VLP_TEST_CERTIFICATES_DIR) + "/" + std::string(name);
}

inline transport::TlsServerSettings test_server_tls() {
  transport::TlsServerSettings tls;
  tls.certificate_file = test_certificate("server.pem");
  tls.private_key_file = test_certificate("server.key");
  return tls;
}

// The server listens over TLS 1.3 with the test server certificate.
inline void use_test_tls(server::ServerConfig& config) {
  config.transport = transport::Kind::kTls;
  config.tls = test_server_tls();
}

// A client context that trusts the test CA (ca_file defaults to it).
inline std::shared_ptr<transport::TlsContext> test_client_tls(transport::TlsClientSettings settings = {}) {
  if (settings.ca_file.empty()) settings.ca_file = test_certificate("ca.pem");
  Expected<std::shared_ptr<transport::TlsContext>> made = transport::make_client_context(settings);
  if (!made) {
    ADD_FAILURE() << made.error().message;
    return nullptr;
  }
  return std::move(*made);
}

// A raw client over TLS to the test server (the context is made once).
inline RawClientOptions tls_client(int receive_buffer_bytes = 0) {
  static const std::shared_ptr<transport::TlsContext> context = test_client_tls();
  RawClientOptions options;
  options.tls = context;
  options.receive_buffer_bytes = receive_buffer_bytes;
  return options;
}

}  // namespace vlp::testing
