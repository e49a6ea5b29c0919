#include "transport/tls_transport.h"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdint>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/bind_cancellation_slot.hpp>
#include <boost/asio/error.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/ssl/error.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <openssl/err.h>
#include <openssl/x509v3.h>

namespace vlp::transport {
namespace {

namespace asio = boost::asio;
using boost::system::error_code;
using tcp = asio::ip::tcp;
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
         reason == SSL_R_HTTP_REQUEST || reason == SSL_R_UNEXPECTED_EOF_WHILE_READING;
}

// ---- the socket BIO -------------------------------------------------------
// OpenSSL's own socket BIO writes with write(2), which raises SIGPIPE on a
// connection the peer has closed (fatal in a library: the SDK cannot own
// the process's signal disposition), and blocks on a blocking descriptor.
// This one uses send(MSG_NOSIGNAL | MSG_DONTWAIT) and recv(MSG_DONTWAIT) on
// the transport's socket, whose descriptor it looks up at each call (a
// client's socket is opened only when it connects, after the BIO is made).

int descriptor(BIO* bio) { return static_cast<tcp::socket*>(BIO_get_data(bio))->native_handle(); }

bool would_block(int error) { return error == EAGAIN || error == EWOULDBLOCK || error == EINTR; }

int bio_write(BIO* bio, const char* data, int size) {
  BIO_clear_retry_flags(bio);
  const ssize_t n = ::send(descriptor(bio), data, static_cast<std::size_t>(size), MSG_NOSIGNAL | MSG_DONTWAIT);
  if (n < 0 && would_block(errno)) BIO_set_retry_write(bio);
  return static_cast<int>(n);
}

int bio_read(BIO* bio, char* out, int size) {
  BIO_clear_retry_flags(bio);
  const ssize_t n = ::recv(descriptor(bio), out, static_cast<std::size_t>(size), MSG_DONTWAIT);
  if (n < 0 && would_block(errno)) BIO_set_retry_read(bio);
  return static_cast<int>(n);
}

long bio_ctrl(BIO*, int command, long, void*) {
  // Writes go straight to the kernel: a flush has nothing to do.
  return command == BIO_CTRL_FLUSH ? 1 : 0;
}

int bio_create(BIO* bio) {
  BIO_set_init(bio, 1);
  return 1;
}

const BIO_METHOD* socket_bio_method() {
  static BIO_METHOD* const method = [] {
    BIO_METHOD* m = BIO_meth_new(BIO_get_new_index() | BIO_TYPE_SOURCE_SINK, "vlp socket");
    if (m != nullptr) {
      BIO_meth_set_write(m, bio_write);
      BIO_meth_set_read(m, bio_read);
      BIO_meth_set_ctrl(m, bio_ctrl);
      BIO_meth_set_create(m, bio_create);
    }
    return m;
  }();
  return method;
}

// ---- OpenSSL results in Asio's terms ---------------------------------------
// Asio's TLS stream reported errors this way, and tls_failure(),
// is_end_of_stream() and the callers' messages rely on it: SSL errors in the
// ssl category with OpenSSL's packed code, the peer's close_notify as eof,
// an end without one as stream_truncated, socket errors as system errors.

enum class Want { kNothing, kRead, kWrite };

// After an SSL call that returned `ret` <= 0 (with errno as it left it):
// what to wait for, or (kNothing) the error in `ec`.
Want classify(SSL* ssl, int ret, int saved_errno, error_code& ec) {
  const int kind = SSL_get_error(ssl, ret);
  if (kind == SSL_ERROR_WANT_READ) return Want::kRead;
  if (kind == SSL_ERROR_WANT_WRITE) return Want::kWrite;
  const unsigned long queued = ERR_get_error();
  if (kind == SSL_ERROR_ZERO_RETURN) {
    ec = asio::error::eof;
  } else if (queued != 0 && ERR_GET_REASON(queued) == SSL_R_UNEXPECTED_EOF_WHILE_READING) {
    ec = asio::ssl::error::stream_truncated;
  } else if (queued != 0) {
    ec = error_code(static_cast<int>(queued), asio::error::get_ssl_category());
  } else if (kind == SSL_ERROR_SYSCALL && saved_errno != 0) {
    ec = error_code(saved_errno, asio::error::get_system_category());
  } else {
    ec = asio::ssl::error::stream_truncated;
  }
  ERR_clear_error();
  return Want::kNothing;
}

tcp::socket::wait_type wait_for(Want want) {
  return want == Want::kRead ? tcp::socket::wait_read : tcp::socket::wait_write;
}

}  // namespace

TlsTransport::TlsTransport(tcp::socket socket, std::shared_ptr<TlsContext> context, bool client,
                           std::string server_name)
    : context_(std::move(context)),
      socket_(std::move(socket)),
      client_(client),
      server_name_(std::move(server_name)) {
  const BIO_METHOD* method = socket_bio_method();
  ssl_ = method != nullptr ? SSL_new(context_->native_handle()) : nullptr;
  if (ssl_ == nullptr) return;
  BIO* bio = BIO_new(method);
  if (bio == nullptr) {
    SSL_free(ssl_);
    ssl_ = nullptr;
    return;
  }
  BIO_set_data(bio, &socket_);
  SSL_set_bio(ssl_, bio, bio);  // ssl_ owns it
  // Partial writes and a moving buffer: write_all() resumes where a write
  // stopped. Buffers are released while empty: idle connections hold none.
  SSL_set_mode(ssl_, SSL_MODE_ENABLE_PARTIAL_WRITE | SSL_MODE_ACCEPT_MOVING_WRITE_BUFFER | SSL_MODE_RELEASE_BUFFERS);
  SSL_set_read_ahead(ssl_, 1);
  SSL_set_default_read_buffer_len(ssl_, kTlsReadAheadBytes);
  if (client_) {
    SSL_set_connect_state(ssl_);
  } else {
    SSL_set_accept_state(ssl_);
  }
}

TlsTransport::~TlsTransport() {
  if (ssl_ != nullptr) SSL_free(ssl_);
}

std::unique_ptr<TlsTransport> TlsTransport::server(tcp::socket socket, std::shared_ptr<TlsContext> context) {
  return std::unique_ptr<TlsTransport>(new TlsTransport(std::move(socket), std::move(context), false, std::string()));
}

Expected<std::unique_ptr<TlsTransport>> TlsTransport::client(tcp::socket socket, std::shared_ptr<TlsContext> context,
                                                             const std::string& server_name) {
  if (server_name.empty()) return make_error(ErrorCode::kInvalidArgument, "TLS needs a server name to verify");
  std::unique_ptr<TlsTransport> transport(new TlsTransport(std::move(socket), std::move(context), true, server_name));
  SSL* ssl = transport->ssl_;
  if (ssl == nullptr) return make_error(ErrorCode::kInternal, "TLS: out of memory for a connection's state");
  error_code not_ip;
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

asio::awaitable<error_code> TlsTransport::handshake() {
  if (ssl_ == nullptr) co_return asio::error::no_memory;
  for (;;) {
    if (closed_) co_return asio::error::operation_aborted;
    ERR_clear_error();
    errno = 0;
    const int ret = SSL_do_handshake(ssl_);
    if (ret == 1) co_return error_code{};
    error_code ec;
    const Want want = classify(ssl_, ret, errno, ec);
    if (want == Want::kNothing) co_return ec;
    auto [waited] = co_await socket_.async_wait(wait_for(want), kTuple);
    if (waited) co_return waited;
  }
}

asio::awaitable<IoResult> TlsTransport::read_some(asio::mutable_buffer into, asio::cancellation_slot cancel) {
  if (into.size() == 0) co_return IoResult{error_code{}, 0};
  auto* out = static_cast<char*>(into.data());
  const std::size_t size = into.size();
  for (;;) {
    if (closed_ || ssl_ == nullptr) co_return IoResult{asio::error::operation_aborted, 0};
    ERR_clear_error();
    errno = 0;
    std::size_t got = 0;
    const int ret = SSL_read_ex(ssl_, out, size, &got);
    if (ret == 1) {
      // Every record already here, without waiting: OpenSSL's read-ahead
      // buffer and the socket may hold several.
      while (got < size) {
        std::size_t more = 0;
        if (SSL_read_ex(ssl_, out + got, size - got, &more) != 1) {
          // Nothing more now, or an error that the next read_some() meets
          // again (OpenSSL keeps a fatal state; the socket keeps its end).
          ERR_clear_error();
          break;
        }
        got += more;
      }
      co_return IoResult{error_code{}, got};
    }
    error_code ec;
    const Want want = classify(ssl_, ret, errno, ec);
    if (want == Want::kNothing) co_return IoResult{ec, 0};
    auto [waited] = co_await socket_.async_wait(wait_for(want), asio::bind_cancellation_slot(cancel, kTuple));
    if (waited) co_return IoResult{waited, 0};
  }
}

asio::awaitable<error_code> TlsTransport::write_all(const std::uint8_t* data, std::size_t size, std::size_t& written) {
  std::size_t done = 0;
  while (done < size) {
    if (closed_ || ssl_ == nullptr) co_return asio::error::operation_aborted;
    ERR_clear_error();
    errno = 0;
    std::size_t n = 0;
    const int ret = SSL_write_ex(ssl_, data + done, size - done, &n);
    if (ret == 1) {
      done += n;
      written += n;
      continue;
    }
    error_code ec;
    const Want want = classify(ssl_, ret, errno, ec);
    if (want == Want::kNothing) co_return ec;
    auto [waited] = co_await socket_.async_wait(wait_for(want), kTuple);
    if (waited) co_return waited;
  }
  co_return error_code{};
}

asio::awaitable<IoResult> TlsTransport::write(std::span<const asio::const_buffer> buffers) {
  // Small messages are gathered first (see kMaxCoalescedWriteBytes).
  std::size_t total = 0;
  std::size_t written = 0;
  for (std::size_t i = 0; i < buffers.size();) {
    if (buffers[i].size() >= kMaxCoalescedWriteBytes) {
      const error_code ec =
          co_await write_all(static_cast<const std::uint8_t*>(buffers[i].data()), buffers[i].size(), written);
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
    const error_code ec = co_await write_all(coalesced_.data(), coalesced_.size(), written);
    if (ec) co_return IoResult{ec, written};
    total += coalesced_.size();
  }
  // A burst's buffer is not kept at its peak size for an idle connection.
  if (coalesced_.capacity() > 2 * kMaxCoalescedWriteBytes) coalesced_ = {};
  co_return IoResult{error_code{}, total};
}

void TlsTransport::close() {
  closed_ = true;
  error_code ignored;
  socket_.shutdown(tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
}

std::optional<TlsFailure> TlsTransport::tls_failure(const error_code& ec) const {
  if (ssl_ == nullptr) return std::nullopt;
  const char* peer = client_ ? "the server" : "the client";
  // Our own verification of the peer's certificate comes first: it names
  // the reason (unknown CA, name mismatch, expired).
  // (OpenSSL keeps the result of a failed verification, not the
  // certificate that failed it.)
  const long verify = SSL_get_verify_result(ssl_);
  if (verify != X509_V_OK) {
    std::string reason = std::string(peer) + "'s certificate was rejected: " + X509_verify_cert_error_string(verify);
    if (client_ && verify == X509_V_ERR_HOSTNAME_MISMATCH) reason += " (expected '" + server_name_ + "')";
    if (client_ && verify == X509_V_ERR_IP_ADDRESS_MISMATCH) reason += " (expected '" + server_name_ + "')";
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
    return TlsFailure{true, std::string(peer) + " refused " + (client_ ? "this client's" : "the server's") +
                                " certificate: " + said};
  }
  if (is_not_tls(reason_code)) {
    return TlsFailure{false, std::string(peer) + " does not speak TLS 1.3 (" + said +
                                 (client_ ? "); is it a plain-TCP server?" : ")")};
  }
  return TlsFailure{false, "TLS: " + said};
}

std::string TlsTransport::describe() const {
  if (ssl_ == nullptr) return "TLS (no state)";
  const SSL_CIPHER* cipher = SSL_get_current_cipher(ssl_);
  return std::string(SSL_get_version(ssl_)) + " " + (cipher != nullptr ? SSL_CIPHER_get_name(cipher) : "(no cipher yet)");
}

}  // namespace vlp::transport
