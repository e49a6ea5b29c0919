#pragma once
// A small blocking client for the admin session (docs/protocol.md): connect
// to the server (TLS 1.3 unless plain TCP is asked for), send AdminRequest
// frames, read the matching AdminReply.
// Every step (resolve, connect, write, read) has a deadline, so an operator
// never waits on a server that hangs.
//
// Thread safety: none; one call at a time per client. The CLI makes one
// call per run.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "admin/endpoint.h"
#include "core/expected.h"
#include "transport/tls_settings.h"
#include "vlp/v1/admin.pb.h"

namespace vlp::admin {

// A downloaded map may be large; the reply may be up to the protocol's
// absolute limit (a server configured lower refuses earlier).
inline constexpr std::uint32_t kMaxReplyBodyBytes = 64u << 20;
inline constexpr std::chrono::milliseconds kDefaultTimeout{5000};
inline constexpr std::chrono::milliseconds kMaxTimeout{3600 * 1000};

struct AdminClientOptions {
  Endpoint endpoint;
  std::string token;  // the credential every request carries
  std::chrono::milliseconds timeout = kDefaultTimeout;  // per call, and for connecting
  // TLS 1.3 unless plaintext: the server's certificate must chain to
  // tls.ca_file and name tls.server_name (empty: the endpoint's host).
  bool plaintext = false;
  transport::TlsClientSettings tls;
};

// Why a call produced no reply. The CLI turns all of these into exit code 3.
enum class TransportFailure {
  kConnectionFailed,  // resolve or connect failed, or the server closed the connection
  kTimeout,           // no answer within the timeout
  kProtocolError,     // the bytes that came back were not a reply to our request
  kTlsFailed,         // the TLS handshake failed (or the TLS files could not be used)
  kCertificateRejected,  // the server's certificate (or ours, by the server) was refused
};
const char* to_string(TransportFailure failure);

struct CallError {
  TransportFailure failure = TransportFailure::kConnectionFailed;
  std::string message;  // names the server and what happened
};

// The reply, or why there is none. A reply whose result is not OK is a
// reply (the server refused); an Error message from the server is turned
// into a reply with its code and message, since it too is the server's
// answer to the request.
struct CallResult {
  bool ok = false;
  v1::AdminReply reply;
  CallError error;
};

class AdminClient {
 public:
  // Resolves and connects within options.timeout.
  static std::unique_ptr<AdminClient> create(AdminClientOptions options);
  ~AdminClient();
  AdminClient(const AdminClient&) = delete;
  AdminClient& operator=(const AdminClient&) = delete;

  // Sets request_id (a counter) and credentials (the token), sends the
  // request, and waits for the reply with that id. Connects on first use;
  // after a transport failure the connection is dropped and the next call
  // reconnects.
  CallResult call(v1::AdminRequest request);

  const AdminClientOptions& options() const { return options_; }

 private:
  explicit AdminClient(AdminClientOptions options);
  struct Connection;  // Asio stays out of this header

  AdminClientOptions options_;
  std::unique_ptr<Connection> connection_;
  bool authenticated_ = false;  // the server accepted our credential on this connection
  std::uint64_t next_request_id_ = 1;
};

}  // namespace vlp::admin
