#pragma once
// The handle a subscribe_* call returns. The callback stays registered while
// the handle lives; destroying or reset()ting it unsubscribes.

#include <functional>

#include <vlp/export.h>

namespace vlp::sdk {

// Move-only. After reset() (or the destructor) returns, the callback is not
// running and will not be called again, with one exception: reset() from
// inside the callback itself returns at once and the callback simply
// finishes. reset() waits for a callback running on the SDK's thread, so do
// not hold a lock that callback needs while calling it.
// A handle may outlive its Client; reset() is then a no-op.
class VLP_SDK_EXPORT Subscription {
 public:
  Subscription() = default;
  // Used by the SDK: `cancel` is called once, by reset().
  explicit Subscription(std::function<void()> cancel);
  Subscription(Subscription&& other) noexcept;
  Subscription& operator=(Subscription&& other) noexcept;
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  ~Subscription();

  void reset();
  bool active() const { return static_cast<bool>(cancel_); }

 private:
  std::function<void()> cancel_;
};

}  // namespace vlp::sdk
