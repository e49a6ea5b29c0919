#include "transport/transport.h"

#include <boost/asio/error.hpp>
#include <boost/asio/ssl/error.hpp>

namespace vlp::transport {

bool is_end_of_stream(const boost::system::error_code& ec) {
  return ec == boost::asio::error::eof || ec == boost::asio::ssl::error::stream_truncated;
}

}  // namespace vlp::transport
