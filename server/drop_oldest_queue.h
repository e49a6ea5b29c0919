#pragma once
// A FIFO with a fixed capacity that makes room by evicting its oldest
// element. Used for a robot's frames in flight: a frame that waited longest
// is the least useful one (its pose is the most out of date), so under
// overload the server answers fresh frames and reports the old ones dropped.
//
// Thread safety: none; the owner serialises access (RobotPipeline holds a
// mutex around it).

#include <cstddef>
#include <deque>
#include <optional>
#include <utility>

namespace vlp::server {

template <typename T>
class DropOldestQueue {
 public:
  // capacity >= 1 (a zero capacity is raised to 1: the newest always fits).
  explicit DropOldestQueue(std::size_t capacity) : capacity_(capacity == 0 ? 1 : capacity) {}

  // Appends; if the queue was full, returns the evicted oldest element.
  std::optional<T> push(T value) {
    std::optional<T> evicted;
    if (items_.size() >= capacity_) {
      evicted.emplace(std::move(items_.front()));
      items_.pop_front();
    }
    items_.push_back(std::move(value));
    return evicted;
  }

  std::optional<T> pop() {
    if (items_.empty()) return std::nullopt;
    std::optional<T> out(std::move(items_.front()));
    items_.pop_front();
    return out;
  }

  // The oldest element; the queue must not be empty.
  const T& front() const { return items_.front(); }
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
};

}  // namespace vlp::server
