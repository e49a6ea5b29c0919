#pragma once
// "HOST:PORT" as operators type it: 127.0.0.1:7700, server.lan:7700,
// [::1]:7700.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/expected.h"

namespace vlp::admin {

inline constexpr std::uint16_t kDefaultPort = 7700;
inline constexpr std::string_view kDefaultServer = "127.0.0.1:7700";
inline constexpr std::size_t kMaxHostBytes = 253;  // the longest DNS name

struct Endpoint {
  std::string host;  // without brackets for IPv6
  std::uint16_t port = kDefaultPort;
};

// kInvalidArgument naming the text when it is not HOST:PORT with a port in
// 1..65535.
Expected<Endpoint> parse_endpoint(std::string_view text);

std::string to_string(const Endpoint& endpoint);

}  // namespace vlp::admin
