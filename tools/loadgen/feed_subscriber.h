#pragma once
// Live feed subscribers under load (--feed-subscribers): WebSocket clients
// of GET /api/v1/buildings/{b}/feed that read every message and take each
// position's delay, answered_unix_ns (the server's clock when the robot was
// answered) to the moment it was read here (the same machine's clock).
//
// Thread safety: none; run on the load generator's io_context (one thread).

#include <cstdint>
#include <string>
#include <vector>

#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>

namespace vlp::loadgen {

struct FeedStats {
  bool recording = false;  // set for the measured window
  std::uint64_t subscribed = 0;
  std::uint64_t messages = 0;   // while recording
  std::uint64_t positions = 0;  // while recording
  std::uint64_t failures = 0;   // refused upgrades, closes by the server
  std::vector<std::uint32_t> delays_us;  // position answered -> read, while recording
  std::string last_failure;
};

// Reads until `stop_at` (steady clock) or the server closes.
boost::asio::awaitable<void> run_feed_subscriber(boost::asio::ip::tcp::endpoint http, std::string building,
                                                 std::string credential, std::chrono::steady_clock::time_point stop_at,
                                                 FeedStats& stats);

}  // namespace vlp::loadgen
