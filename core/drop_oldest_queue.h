#pragma once
// A FIFO with a fixed capacity that makes room by dropping its oldest
// entry. Where the newest matters most: a robot's frames in flight on the
// server (the frame that waited longest has the most out-of-date pose, so
// under overload fresh frames are answered and the old reported dropped),
// and the SDK's outgoing frames and samples (a robot's control loop must
// never wait for the queue).
//
// Thread safety: none; the owner serialises access.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace vlp {

template <typename T>
class DropOldestQueue {
 public:
  // capacity 0 keeps nothing: every push is dropped at once.
  explicit DropOldestQueue(std::size_t capacity) : capacity_(capacity) {}

  // Appends `value`; if that makes the queue exceed its capacity the oldest
  // entry is removed, counted and returned (so the caller can report or
  // recycle it).
  std::optional<T> push(T value) {
    if (capacity_ == 0) {
      ++dropped_;
      return std::optional<T>(std::move(value));
    }
    std::optional<T> dropped;
    if (items_.size() >= capacity_) {
      dropped.emplace(std::move(items_.front()));
      items_.pop_front();
      ++dropped_;
    }
    items_.push_back(std::move(value));
    return dropped;
  }

  std::optional<T> pop() {
    if (items_.empty()) return std::nullopt;
    std::optional<T> value(std::move(items_.front()));
    items_.pop_front();
    return value;
  }

  // The oldest entry; the queue must not be empty.
  const T& front() const { return items_.front(); }
  // The newest entry; the queue must not be empty.
  const T& back() const { return items_.back(); }
  void clear() { items_.clear(); }
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  std::size_t capacity() const { return capacity_; }
  // Entries dropped to make room, since construction.
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
  std::uint64_t dropped_ = 0;
};

}  // namespace vlp
