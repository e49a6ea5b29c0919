#pragma once
// Where a robot pipeline's answers go: the session that writes them to the
// socket. The pipeline encodes on the worker pool and hands finished frames
// (header + body) over; the sink moves them onto its own strand.
//
// Thread safety: deliver() must be safe to call from any thread.

#include <cstdint>
#include <vector>

namespace vlp::server {

class ReplySink {
 public:
  virtual ~ReplySink() = default;
  virtual void deliver(std::vector<std::uint8_t> encoded_frame) = 0;
};

}  // namespace vlp::server
