// TLS contexts from settings: what an operator's mistake looks like in the
// error (the setting, the file, the reason), with the certificates made at
// build time (scripts/make-test-certificates.sh, VLP_TEST_CERTIFICATES_DIR).
#include "transport/tls_context.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <openssl/ssl.h>

namespace vlp::transport {
namespace {

std::string cert(const std::string& name) { return std::string(VLP_TEST_CERTIFICATES_DIR) + "/" + name; }

std::string error_of(const Expected<std::shared_ptr<TlsContext>>& made) {
  return made ? std::string("(no error)") : made.error().message;
}

TlsServerSettings server_settings() { return {cert("server.pem"), cert("server.key"), "", false}; }

TEST(TlsContext, TheTestCertificatesMakeTls13OnlyContexts) {
  Expected<std::shared_ptr<TlsContext>> server = make_server_context(server_settings());
  ASSERT_TRUE(server) << error_of(server);
  EXPECT_EQ(SSL_CTX_get_min_proto_version((*server)->native_handle()), TLS1_3_VERSION);
  Expected<std::shared_ptr<TlsContext>> client = make_client_context({cert("ca.pem"), "", "", ""});
  ASSERT_TRUE(client) << error_of(client);
  EXPECT_EQ(SSL_CTX_get_min_proto_version((*client)->native_handle()), TLS1_3_VERSION);
  EXPECT_TRUE(make_client_context({cert("ca.pem"), "localhost", cert("client.pem"), cert("client.key")}));
}

TEST(TlsContext, EachBadFileIsNamedWithItsSettingAndReason) {
  TlsServerSettings s = server_settings();
  s.certificate_file = cert("no-such.pem");
  EXPECT_EQ(error_of(make_server_context(s)), "tls.certificate_file '" + cert("no-such.pem") + "' does not exist");
  s = server_settings();
  s.certificate_file = VLP_TEST_CERTIFICATES_DIR;
  EXPECT_NE(error_of(make_server_context(s)).find("is not a regular file"), std::string::npos);
  s = server_settings();
  s.private_key_file = cert("client.key");  // a key, but not the server certificate's
  EXPECT_NE(error_of(make_server_context(s)).find("does not belong to tls.certificate_file"), std::string::npos)
      << error_of(make_server_context(s));
  s = server_settings();
  s.certificate_file = cert("server.key");  // a key where the certificate should be
  EXPECT_NE(error_of(make_server_context(s)).find("is not a PEM certificate"), std::string::npos)
      << error_of(make_server_context(s));
  s = server_settings();
  s.private_key_file = "";
  EXPECT_EQ(error_of(make_server_context(s)), "tls.private_key_file is not set");
  s = server_settings();
  s.require_client_certificate = true;
  EXPECT_NE(error_of(make_server_context(s)).find("needs tls.client_ca_file"), std::string::npos);
  s.client_ca_file = cert("server.key");
  EXPECT_NE(error_of(make_server_context(s)).find("tls.client_ca_file"), std::string::npos);
  s.client_ca_file = cert("ca.pem");
  EXPECT_TRUE(make_server_context(s));
}

TEST(TlsContext, AFileOverTheLimitIsRefusedUnread) {
  const std::filesystem::path big = std::filesystem::temp_directory_path() / "vlp-tls-context-test-big.pem";
  {
    std::ofstream out(big, std::ios::binary);
    out << std::string(kMaxTlsFileBytes + 1, 'x');
  }
  const std::string error = error_of(make_client_context({big.string(), "", "", ""}, kClientFlagNames));
  EXPECT_NE(error.find("--ca-file '"), std::string::npos) << error;
  EXPECT_NE(error.find("above " + std::to_string(kMaxTlsFileBytes)), std::string::npos) << error;
  std::filesystem::remove(big);
}

TEST(TlsContext, AClientCertificateNeedsItsKey) {
  EXPECT_NE(error_of(make_client_context({cert("ca.pem"), "", cert("client.pem"), ""})).find("give both or neither"),
            std::string::npos);
  EXPECT_NE(error_of(make_client_context({"", "", "", ""})).find("tls.ca_file is not set"), std::string::npos);
}

}  // namespace
}  // namespace vlp::transport
