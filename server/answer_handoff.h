#pragma once
// How answers from the worker pool reach a session's writer. While the
// writer has nothing queued, in flight or handed off, an answer goes
// straight to the socket (one non-blocking send on the worker,
// Transport::try_write_now: plain TCP only; TLS's stream belongs to the
// strand) instead of a hand-over to the I/O thread per answer. Anything else
// is handed off (in the order offered, a partly sent answer's rest first)
// and taken by the writer on the strand.
//
// The mutex orders the two: take() and close() stop direct sends under it
// before the writer queues or the session closes, and the writer opens them
// again only with nothing handed off, so answers leave whole and in order,
// and a direct send never touches a closed (and maybe reused) descriptor.
//
// Thread safety: offer() from any thread; the rest on the session's strand.

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace vlp::server {

class AnswerHandoff {
 public:
  using Bytes = std::vector<std::uint8_t>;

  enum class Offered : std::uint8_t {
    kSent,            // written whole, directly
    kHandedOff,       // joins a hand-over already posted
    kFirstHandedOff,  // the first of a batch: post the hand-over to the strand
    kDropped,         // the session is closed
  };

  // `try_send(span) -> std::optional<std::size_t>` writes what the socket
  // takes now (Transport::try_write_now); called under the lock.
  template <typename TrySend>
  Offered offer(Bytes encoded, TrySend&& try_send) {
    std::lock_guard lock(mutex_);
    if (writer_ == Writer::kClosed) return Offered::kDropped;
    if (writer_ == Writer::kIdle) {
      const std::size_t sent = try_send(std::span<const std::uint8_t>(encoded)).value_or(0);
      if (sent == encoded.size()) return Offered::kSent;
      // The socket's buffer is full (or the send failed, or the transport
      // writes only from the strand: TLS): the rest goes through the
      // writer, which writes it before anything else (or meets the error
      // itself and closes).
      writer_ = Writer::kBusy;
      if (sent > 0) encoded.erase(encoded.begin(), encoded.begin() + static_cast<std::ptrdiff_t>(sent));
    }
    handed_off_.push_back(std::move(encoded));
    return handed_off_.size() == 1 ? Offered::kFirstHandedOff : Offered::kHandedOff;
  }

  // The writer (or a message queued on the strand) takes over: direct sends
  // stop; what was handed off, in order.
  std::vector<Bytes> take();
  // The writer has nothing queued: direct sends open again, unless answers
  // wait here for a hand-over that has not run yet (false: take() them).
  bool open_direct();
  // Waits out a direct send in progress; none start again, and what is
  // handed off is dropped.
  void close();

 private:
  enum class Writer : std::uint8_t { kBusy, kIdle, kClosed };

  std::mutex mutex_;
  Writer writer_ = Writer::kBusy;  // guarded by mutex_
  std::vector<Bytes> handed_off_;  // guarded by mutex_
};

}  // namespace vlp::server
