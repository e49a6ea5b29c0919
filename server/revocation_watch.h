#pragma once
// Ends the sessions of credentials revoked by another process (a second
// server or a vlp-admin against another server on the same store):
// every kRevocationPollInterval the store's count of revoked credentials is
// read (one row; it only grows), and when it moved the revoked key ids are
// read and their sessions ended (SessionRegistry::end_sessions_of). A
// revocation through this server's own admin request ends them at once
// (credential_admin.cpp), without waiting for this.
//
// Thread safety: start() and stop() on the I/O thread (the server's); the
// store reads run on the worker pool.

#include <chrono>
#include <cstdint>
#include <optional>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include "server/server_context.h"

namespace vlp::server {

// Half the "within about a second" a revoked robot gets, so a poll and the
// close that follows fit in it.
inline constexpr std::chrono::milliseconds kRevocationPollInterval{500};

class RevocationWatch {
 public:
  RevocationWatch(boost::asio::io_context& io, ServerContext& context) : context_(context), timer_(io) {}

  // Spawns the polling loop on the I/O context (no-op without a store).
  void start();
  void stop();

 private:
  boost::asio::awaitable<void> loop();
  // On the pool: reads the count and, if it moved, ends the revoked ones' sessions.
  bool check();

  ServerContext& context_;
  boost::asio::steady_timer timer_;
  bool stopped_ = false;
  std::optional<std::uint64_t> last_count_;  // pool only (one check at a time)
};

}  // namespace vlp::server
