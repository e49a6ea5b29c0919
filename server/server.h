#pragma once
// vlp-server's runtime: the acceptor, the I/O thread, the worker pool, the
// periodic map check, the HTTP side, and the shutdown sequence.
//
//   I/O thread (one io_context, one thread): sessions' reads, writes and
//     cheap checks; each session on its own strand.
//   HTTP thread (an io_context of its own, one thread, when http_enabled):
//     /metrics, /healthz, /readyz and the JSON API (http_server.h,
//     http_service.h), so that rendering an answer never holds up a robot's
//     read; it reads the server's state through thread-safe snapshots.
//   worker pool (asio::thread_pool, config.worker_threads): PNG decoding,
//     frame decoding and solving (one strand per robot), store access.
//   admin pool (config.admin_threads): admin requests, survey sessions'
//     frames, the survey solver, survey checkpoints (server_context.h).
//
// Start-up loads the surveys' checkpoints (survey_checkpointer.h) before
// the first connection is accepted; they are flushed every
// kSurveyFlushInterval and once more at shutdown.
//
// Shutdown (request_stop, SIGINT/SIGTERM): stop accepting; every session
// stops reading, gets its in-flight frames answered (at most
// shutdown_grace_ms), sends Error SHUTTING_DOWN and closes; then the
// threads end. The HTTP side serves until then (/readyz answers 503
// from the start of the shutdown).
//
// Its supervisor (systemd, through vlp-server's main) hears of it through
// SupervisorHooks: a heartbeat from a timer on the I/O loop, and the start
// of the shutdown.
//
// Thread safety: start/wait from the owning thread; request_stop from any.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>

#include "core/expected.h"
#include "server/http_service.h"
#include "server/credential_source.h"
#include "server/map_source.h"
#include "server/revocation_watch.h"
#include "server/server_config.h"
#include "server/server_context.h"
#include "server/supervisor_hooks.h"
#include "transport/tls_context.h"

namespace vlp::server {

class Server {
 public:
  // The config must pass validate(). `credentials` (usually the same store
  // as `maps`: store_credential_source.h) may be null: then only the
  // configured tokens are accepted.
  Server(ServerConfig config, std::shared_ptr<MapSource> maps, std::shared_ptr<CredentialSource> credentials = nullptr);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Loads the TLS certificate and key (config.transport tls; a missing or
  // mismatched file is an error), reads the map store's catalogue, binds
  // the listeners and starts the threads. After it, port() and http_port() are the bound ports (useful
  // with port 0).
  Status start();
  // SIGINT and SIGTERM start the graceful shutdown (vlp-server's main).
  void stop_on_signals();
  // Before start(): the heartbeat runs from start() until the I/O thread ends.
  void set_supervisor_hooks(SupervisorHooks hooks) { supervisor_ = std::move(hooks); }
  void request_stop();
  // Blocks until the shutdown has finished and the threads have ended.
  void wait();

  std::uint16_t port() const { return port_; }
  std::uint16_t http_port() const { return http_port_; }
  ServerContext& context() { return *context_; }

 private:
  boost::asio::awaitable<void> accept_loop();
  boost::asio::awaitable<void> map_poll_loop();
  boost::asio::awaitable<void> learning_flush_loop();
  boost::asio::awaitable<void> survey_flush_loop();
  boost::asio::awaitable<void> heartbeat_loop();
  void flush_surveys();  // on the calling thread: expiry and the store's I/O
  void flush_learnings();  // on the calling thread: the store's I/O
  boost::asio::awaitable<void> shutdown_sequence();
  boost::asio::awaitable<void> reject(boost::asio::ip::tcp::socket socket);
  Status start_transport();  // the TLS context, or the plain-TCP warning
  Status start_http();
  void stop_http();  // from any thread: closes the listener, ends the HTTP thread

  // Declared first so that it is destroyed last: sessions refer to it.
  std::unique_ptr<ServerContext> context_;
  std::unique_ptr<HttpService> http_service_;  // outlives the HTTP connections
  boost::asio::io_context io_{1};
  boost::asio::ip::tcp::acceptor acceptor_{io_};
  boost::asio::io_context http_io_{1};
  boost::asio::ip::tcp::acceptor http_acceptor_{http_io_};
  std::thread http_thread_;
  boost::asio::steady_timer poll_timer_{io_};
  boost::asio::steady_timer learning_timer_{io_};
  std::optional<RevocationWatch> revocations_;  // made once context_ is
  // The robots' listener's TLS context (start()); null for plain TCP.
  std::shared_ptr<transport::TlsContext> tls_context_;
  boost::asio::steady_timer survey_timer_{io_};
  boost::asio::steady_timer heartbeat_timer_{io_};
  SupervisorHooks supervisor_;
  std::optional<boost::asio::signal_set> signals_;
  std::thread io_thread_;
  std::atomic<bool> stop_requested_{false};
  bool joined_ = false;
  bool rejecting_ = false;  // accept loop only: over max_connections since the last admitted one
  std::uint16_t port_ = 0;
  std::uint16_t http_port_ = 0;
};

}  // namespace vlp::server
