#pragma once
// The byte stream under a connection: plain TCP or TLS over TCP. The
// server's sessions, the SDK's network link, vlp-admin, vlp-loadgen and the
// system tests' clients read and write through this one interface, so the
// protocol code above it is the same whichever transport a deployment
// chose. It is the transport half of a session (the protocol half, framing
// and the handshake of docs/protocol.md, stays with the caller).
//
// Thread safety: like an Asio socket. Every call but try_write_now() runs on
// the executor the socket was made on (the session's strand, the SDK's
// network thread); at most one read_some() and one write() are outstanding
// at a time. try_write_now() may be called from any thread, but never
// concurrently with another try_write_now() or with close() (the server's
// session serialises them with its send mutex).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <tuple>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/cancellation_signal.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/system/error_code.hpp>

#include "transport/kind.h"

namespace vlp::transport {

using IoResult = std::tuple<boost::system::error_code, std::size_t>;

// Why the TLS layer ended a connection (Transport::tls_failure()).
struct TlsFailure {
  // A certificate was refused: the peer's, here (wrong CA, wrong name,
  // expired), or ours, by the peer (a client certificate the server
  // requires, missing or not from its CA).
  bool certificate = false;
  std::string reason;  // e.g. "the server's certificate was rejected: hostname mismatch"
};

class Transport {
 public:
  virtual ~Transport() = default;

  virtual Kind kind() const = 0;
  // The TCP socket under it: endpoints, options, connecting a client.
  virtual boost::asio::ip::tcp::socket& socket() = 0;

  // Before anything is read or written: the TLS handshake (server or client
  // side, as made); nothing for plain TCP. A failure leaves the transport
  // unusable: close it.
  virtual boost::asio::awaitable<boost::system::error_code> handshake() = 0;
  // At least one byte into `into`, or an error (end of stream included:
  // is_end_of_stream()). `cancel` may cancel the read (terminal).
  virtual boost::asio::awaitable<IoResult> read_some(boost::asio::mutable_buffer into,
                                                     boost::asio::cancellation_slot cancel = {}) = 0;
  // All of `buffers`, in order, or an error.
  virtual boost::asio::awaitable<IoResult> write(std::span<const boost::asio::const_buffer> buffers) = 0;
  // Writes what the kernel takes now, without waiting, from the calling
  // thread: the bytes taken (0 when the socket's buffer is full or the
  // write failed; the rest then goes through write(), which meets the
  // error itself). nullopt when the transport cannot write outside its
  // executor (TLS: the stream's state belongs to it); use write().
  virtual std::optional<std::size_t> try_write_now(std::span<const std::uint8_t> bytes) = 0;
  // Closes the connection at once; pending operations complete with
  // operation_aborted. No TLS close_notify is sent: the wire protocol ends
  // a session with its own fatal Error, so a truncation tells a peer
  // nothing it could act on, and a close never waits for the peer.
  virtual void close() = 0;
  // When `ec` (from handshake() or read_some()) is the TLS layer refusing
  // the connection, why; nullopt for plain TCP and for failures below TLS
  // (a reset, a closed socket).
  virtual std::optional<TlsFailure> tls_failure(const boost::system::error_code& ec) const = 0;
  // "plain TCP", or the TLS version and cipher once the handshake is done.
  virtual std::string describe() const = 0;
};

// The peer closed the stream (TCP end of file, or TLS without close_notify).
bool is_end_of_stream(const boost::system::error_code& ec);

}  // namespace vlp::transport
