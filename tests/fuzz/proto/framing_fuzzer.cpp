// Arbitrary bytes through the stream splitter, in chunks whose sizes come
// from the input itself, so that header parsing meets every split point.
#include <cstddef>
#include <cstdint>
#include <span>

#include "proto/framing.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  vlp::proto::FrameSplitter splitter(1u << 16);
  for (std::size_t i = 1; i < size; i += chunk) {
    const std::size_t n = i + chunk <= size ? chunk : size - i;
    if (!splitter.feed(std::span<const std::uint8_t>(data + i, n)).ok()) break;
    for (const auto& message : splitter.take_messages()) {
      if (message.body.size() > (1u << 16)) __builtin_trap();
    }
  }
  return 0;
}
