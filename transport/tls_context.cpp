#include "transport/tls_context.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509.h>

namespace vlp::transport {
namespace {

namespace fs = std::filesystem;

Error invalid(const std::string& setting, const std::string& path, const std::string& why) {
  return make_error(ErrorCode::kInvalidArgument, setting + " '" + path + "' " + why);
}

// Checked before OpenSSL reads the file, whose own messages ("no such
// file", "system library") do not say which setting was wrong.
Status check_file(const std::string& setting, const std::string& path) {
  if (path.empty()) return make_error(ErrorCode::kInvalidArgument, setting + " is not set");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return invalid(setting, path, "does not exist");
  if (!fs::is_regular_file(status)) return invalid(setting, path, "is not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) return invalid(setting, path, "cannot be read: " + ec.message());
  if (size > kMaxTlsFileBytes) {
    return invalid(setting, path, "is " + std::to_string(size) + " bytes, above " + std::to_string(kMaxTlsFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return invalid(setting, path, std::string("cannot be read: ") + std::strerror(errno));
  return Status::Ok();
}

// An encrypted key would otherwise make OpenSSL ask for a passphrase on
// the terminal of a service.
int refuse_passphrase(char*, int, int, void*) { return 0; }

void tls13_only(SSL_CTX* ctx) {
  SSL_CTX_set_min_proto_version(ctx, TLS1_3_VERSION);
  SSL_CTX_set_options(ctx, SSL_OP_NO_COMPRESSION);
  SSL_CTX_set_max_cert_list(ctx, static_cast<long>(kMaxPeerCertificateChainBytes));
  SSL_CTX_set_default_passwd_cb(ctx, refuse_passphrase);
}

Status use_certificate_and_key(SSL_CTX* ctx, const std::string& cert_setting, const std::string& key_setting,
                               const std::string& certificate, const std::string& key) {
  if (Status s = check_file(cert_setting, certificate); !s) return s;
  if (Status s = check_file(key_setting, key); !s) return s;
  if (SSL_CTX_use_certificate_chain_file(ctx, certificate.c_str()) != 1) {
    return invalid(cert_setting, certificate, "is not a PEM certificate: " + take_openssl_error("unreadable"));
  }
  if (SSL_CTX_use_PrivateKey_file(ctx, key.c_str(), SSL_FILETYPE_PEM) != 1) {
    const bool mismatch = ERR_GET_REASON(ERR_peek_last_error()) == X509_R_KEY_VALUES_MISMATCH;
    const std::string why = take_openssl_error("unreadable");
    if (mismatch) return invalid(key_setting, key, "does not belong to " + cert_setting + " '" + certificate + "'");
    return invalid(key_setting, key, "is not an unencrypted PEM private key: " + why);
  }
  if (SSL_CTX_check_private_key(ctx) != 1) {
    return invalid(key_setting, key, "does not belong to " + cert_setting + " '" + certificate + "'");
  }
  // An expired certificate would make every client refuse the server:
  // better said once at start than by each robot.
  if (X509* x509 = SSL_CTX_get0_certificate(ctx)) {
    if (X509_cmp_current_time(X509_get0_notAfter(x509)) < 0) return invalid(cert_setting, certificate, "has expired");
    if (X509_cmp_current_time(X509_get0_notBefore(x509)) > 0) return invalid(cert_setting, certificate, "is not valid yet");
  }
  return Status::Ok();
}

Status trust(SSL_CTX* ctx, const std::string& setting, const std::string& ca_file) {
  if (Status s = check_file(setting, ca_file); !s) return s;
  if (SSL_CTX_load_verify_locations(ctx, ca_file.c_str(), nullptr) != 1) {
    return invalid(setting, ca_file, "holds no PEM CA certificate: " + take_openssl_error("unreadable"));
  }
  return Status::Ok();
}

}  // namespace

std::string take_openssl_error(const std::string& fallback) {
  unsigned long last = 0;
  while (const unsigned long e = ERR_get_error()) last = e;
  if (last == 0) return fallback;
  const char* reason = ERR_reason_error_string(last);
  return reason != nullptr ? reason : fallback;
}

Expected<std::shared_ptr<TlsContext>> make_server_context(const TlsServerSettings& settings) {
  const std::string setting_prefix = "tls.";
  ERR_clear_error();
  auto context = std::make_shared<TlsContext>(TlsContext::tls_server);
  SSL_CTX* ctx = context->native_handle();
  tls13_only(ctx);
  // Clients do not resume sessions (a robot's connection lasts hours), so
  // the tickets TLS 1.3 sends by default would be two wasted records and
  // an encryption per connection.
  SSL_CTX_set_num_tickets(ctx, 0);
  SSL_CTX_set_session_cache_mode(ctx, SSL_SESS_CACHE_OFF);
  if (Status s = use_certificate_and_key(ctx, setting_prefix + "certificate_file", setting_prefix + "private_key_file",
                                         settings.certificate_file, settings.private_key_file);
      !s) {
    return s.error();
  }
  if (settings.client_ca_file.empty()) {
    if (settings.require_client_certificate) {
      return make_error(ErrorCode::kInvalidArgument, setting_prefix + "require_client_certificate needs " +
                                                         setting_prefix + "client_ca_file");
    }
    return context;
  }
  const std::string ca_setting = setting_prefix + "client_ca_file";
  if (Status s = trust(ctx, ca_setting, settings.client_ca_file); !s) return s.error();
  // Tells clients which CA to pick a certificate for.
  STACK_OF(X509_NAME)* names = SSL_load_client_CA_file(settings.client_ca_file.c_str());
  if (names == nullptr) {
    return invalid(ca_setting, settings.client_ca_file, "holds no CA name: " + take_openssl_error("unreadable"));
  }
  SSL_CTX_set_client_CA_list(ctx, names);
  SSL_CTX_set_verify(ctx, SSL_VERIFY_PEER | (settings.require_client_certificate ? SSL_VERIFY_FAIL_IF_NO_PEER_CERT : 0),
                     nullptr);
  return context;
}

Expected<std::shared_ptr<TlsContext>> make_client_context(const TlsClientSettings& settings,
                                                          const ClientSettingNames& names) {
  ERR_clear_error();
  auto context = std::make_shared<TlsContext>(TlsContext::tls_client);
  SSL_CTX* ctx = context->native_handle();
  tls13_only(ctx);
  if (Status s = trust(ctx, names.ca_file, settings.ca_file); !s) return s.error();
  SSL_CTX_set_verify(ctx, SSL_VERIFY_PEER, nullptr);
  const bool has_certificate = !settings.certificate_file.empty();
  if (has_certificate != !settings.private_key_file.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      names.certificate_file + " and " + names.private_key_file + " go together: give both or neither");
  }
  if (has_certificate) {
    if (Status s = use_certificate_and_key(ctx, names.certificate_file, names.private_key_file,
                                           settings.certificate_file, settings.private_key_file);
        !s) {
      return s.error();
    }
  }
  return context;
}

}  // namespace vlp::transport
