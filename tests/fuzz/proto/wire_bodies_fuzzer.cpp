// Bodies a server receives from robots and admin tools: the first byte
// picks the message (0 Hello, 1 Frame, 2 AdminRequest), the rest is its
// body. Parsing must never crash, and whatever parses goes through the
// conversions the server applies; what converts must survive a round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "proto/conversions.h"

namespace {

using namespace vlp;
using namespace vlp::proto;

void check(bool condition) {
  if (!condition) std::abort();
}

void fuzz_hello(std::span<const std::uint8_t> body) {
  Expected<v1::Hello> hello = parse<v1::Hello>(body);
  if (!hello.ok()) return;
  if (Expected<CameraModel> camera = FromProto(hello->camera()); camera.ok()) {
    check(FromProto(ToProto(*camera)).ok());
  }
  if (Expected<Mount> mount = FromProto(hello->mount()); mount.ok()) {
    check(FromProto(ToProto(*mount)).ok());
  }
  if (Expected<SyncPolicy> policy = FromProto(hello->sync_policy()); policy.ok()) {
    check(*FromProto(ToProto(*policy)) == *policy);
  }
}

void fuzz_frame(std::span<const std::uint8_t> body) {
  Expected<v1::Frame> frame = parse<v1::Frame>(body);
  if (!frame.ok()) return;
  // Re-serialising what was parsed must stay within the limit it came in.
  check(serialize(*frame).ok());
}

void fuzz_admin(std::span<const std::uint8_t> body) {
  Expected<v1::AdminRequest> request = parse<v1::AdminRequest>(body);
  if (!request.ok() || !request->has_map_put()) return;
  Expected<LedMap> map = FromProto(request->map_put().map());
  if (!map.ok()) return;
  Expected<LedMap> again = FromProto(ToProto(*map, 1));
  check(again.ok() && again->leds.size() == map->leds.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> body(data + 1, size - 1);
  switch (data[0] % 3) {
    case 0: fuzz_hello(body); break;
    case 1: fuzz_frame(body); break;
    default: fuzz_admin(body); break;
  }
  return 0;
}
