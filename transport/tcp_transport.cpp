#include "transport/tcp_transport.h"

#include <sys/socket.h>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/bind_cancellation_slot.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

namespace vlp::transport {

namespace asio = boost::asio;
constexpr auto kTuple = asio::as_tuple(asio::use_awaitable);

TcpTransport::TcpTransport(asio::ip::tcp::socket socket) : socket_(std::move(socket)) {}

asio::awaitable<boost::system::error_code> TcpTransport::handshake() { co_return boost::system::error_code{}; }

asio::awaitable<IoResult> TcpTransport::read_some(asio::mutable_buffer into, asio::cancellation_slot cancel) {
  co_return co_await socket_.async_read_some(into, asio::bind_cancellation_slot(cancel, kTuple));
}

asio::awaitable<IoResult> TcpTransport::write(std::span<const asio::const_buffer> buffers) {
  // One gather write (writev): the messages of a batch leave in one syscall.
  co_return co_await asio::async_write(socket_, buffers, kTuple);
}

std::optional<std::size_t> TcpTransport::try_write_now(std::span<const std::uint8_t> bytes) {
  const ssize_t sent = ::send(socket_.native_handle(), bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  return sent > 0 ? static_cast<std::size_t>(sent) : 0;
}

void TcpTransport::close() {
  boost::system::error_code ignored;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
}

}  // namespace vlp::transport
