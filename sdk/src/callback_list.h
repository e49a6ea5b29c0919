#pragma once
// The subscribers of one kind of event. Calls run outside the list's lock,
// so a callback may subscribe or unsubscribe; each entry has its own
// recursive mutex, held while it runs, so that unsubscribing from another
// thread waits for a running call to finish (after reset() returns the
// callback is never running), while unsubscribing from inside the callback
// itself does not deadlock. Thread-safe.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include <vlp/subscription.h>

namespace vlp::sdk::internal {

// Callbacks per list; subscribing beyond this is refused (an inactive handle).
inline constexpr std::size_t kMaxSubscribers = 64;

template <typename T>
class CallbackList : public std::enable_shared_from_this<CallbackList<T>> {
 public:
  // Must be owned by a shared_ptr: the handle keeps a weak reference, so it
  // may safely outlive the list.
  static std::shared_ptr<CallbackList> create() { return std::shared_ptr<CallbackList>(new CallbackList()); }

  Subscription subscribe(std::function<void(const T&)> callback) {
    if (!callback) return Subscription();
    auto entry = std::make_shared<Entry>();
    entry->callback = std::move(callback);
    {
      std::lock_guard lock(mutex_);
      if (entries_.size() >= kMaxSubscribers) return Subscription();
      entries_.push_back(entry);
    }
    std::weak_ptr<CallbackList> weak_list = this->shared_from_this();
    std::weak_ptr<Entry> weak_entry = entry;
    return Subscription([weak_list, weak_entry] {
      if (auto list = weak_list.lock()) list->remove(weak_entry.lock());
      if (auto e = weak_entry.lock()) {
        std::lock_guard call_lock(e->call_mutex);  // waits for a running call
        e->active = false;
        // Release what the callback captured now, not when the list drops
        // the entry, unless it is running (reset from inside the callback).
        if (!e->running) e->callback = nullptr;
      }
    });
  }

  void call(const T& value) {
    std::vector<std::shared_ptr<Entry>> snapshot;
    {
      std::lock_guard lock(mutex_);
      snapshot = entries_;
    }
    for (const auto& entry : snapshot) {
      std::lock_guard call_lock(entry->call_mutex);
      if (!entry->active) continue;
      entry->running = true;
      try {
        entry->callback(value);
      } catch (...) {
        // A throwing callback must not take down the network thread; the
        // contract (client.h) says callbacks do not throw, so drop it.
      }
      entry->running = false;
      if (!entry->active) entry->callback = nullptr;
    }
  }

  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return entries_.size();
  }

 private:
  struct Entry {
    std::recursive_mutex call_mutex;
    bool active = true;
    bool running = false;
    std::function<void(const T&)> callback;
  };

  CallbackList() = default;

  void remove(const std::shared_ptr<Entry>& entry) {
    if (!entry) return;
    std::lock_guard lock(mutex_);
    std::erase(entries_, entry);
  }

  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<Entry>> entries_;
};

}  // namespace vlp::sdk::internal
