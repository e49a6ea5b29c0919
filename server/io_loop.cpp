#include "server/io_loop.h"

#include <algorithm>
#include <thread>

namespace vlp::server {

void run_io_loop(boost::asio::io_context& io, std::chrono::microseconds batch_window) {
  if (batch_window.count() <= 0) {
    io.run();
    return;
  }
  batch_window = std::min(batch_window, kMaxIoBatchWindow);
  while (!io.stopped()) {
    // Everything ready now (poll() also asks the reactor, without blocking).
    if (io.poll() > 0) {
      if (io.stopped()) break;
      std::this_thread::sleep_for(batch_window);
      continue;
    }
    // Nothing was ready: block until something is (0: out of work, done).
    if (io.run_one() == 0) break;
  }
}

}  // namespace vlp::server
