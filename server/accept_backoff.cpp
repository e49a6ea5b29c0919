#include "server/accept_backoff.h"

#include <algorithm>
#include <cerrno>

#include <boost/asio/error.hpp>
#include <spdlog/spdlog.h>

namespace vlp::server {

bool is_resource_exhaustion(const boost::system::error_code& ec) {
  if (ec.category() != boost::system::system_category()) return false;
  const int e = ec.value();
  return e == EMFILE || e == ENFILE || e == ENOBUFS || e == ENOMEM;
}

std::chrono::milliseconds AcceptBackoff::failed(const boost::system::error_code& ec) {
  namespace error = boost::asio::error;
  if (ec == error::connection_aborted || ec == error::connection_reset || ec == error::try_again ||
      ec == error::interrupted) {
    spdlog::debug("{} accept: {}", listener_, ec.message());
    return std::chrono::milliseconds{0};
  }
  if (failures_++ == 0) {
    episode_started_ = std::chrono::steady_clock::now();
    next_ = kFirstAcceptBackoff;
    spdlog::warn("{} accept failed: {}; retrying every {}..{} ms until it works, logged once{}", listener_,
                 ec.message(), kFirstAcceptBackoff.count(), kMaxAcceptBackoff.count(),
                 is_resource_exhaustion(ec) ? " (the process is at its descriptor or memory limit)" : "");
  }
  const std::chrono::milliseconds wait = next_;
  next_ = std::min(next_ * 2, kMaxAcceptBackoff);
  return wait;
}

void AcceptBackoff::succeeded() {
  if (failures_ == 0) return;
  const auto lasted = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                                            episode_started_);
  spdlog::warn("{} accepting again after {} failed accepts over {} ms", listener_, failures_, lasted.count());
  failures_ = 0;
  next_ = kFirstAcceptBackoff;
}

}  // namespace vlp::server
