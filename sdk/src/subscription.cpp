#include <vlp/subscription.h>

#include <utility>

namespace vlp::sdk {

Subscription::Subscription(std::function<void()> cancel) : cancel_(std::move(cancel)) {}

Subscription::Subscription(Subscription&& other) noexcept : cancel_(std::exchange(other.cancel_, nullptr)) {}

Subscription& Subscription::operator=(Subscription&& other) noexcept {
  if (this != &other) {
    reset();
    cancel_ = std::exchange(other.cancel_, nullptr);
  }
  return *this;
}

Subscription::~Subscription() { reset(); }

void Subscription::reset() {
  // Moved out first: cancel_ may destroy state this handle refers to.
  auto cancel = std::exchange(cancel_, nullptr);
  if (cancel) cancel();
}

}  // namespace vlp::sdk
