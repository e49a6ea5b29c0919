#pragma once
// Whether the process's descriptor limit (RLIMIT_NOFILE, systemd's
// LimitNOFILE) holds max_connections and everything else the server opens.
//
// Why: with max_connections above the limit the server accepted until
// accept() failed with EMFILE, and a connection that should have been
// answered TOO_MANY_CONNECTIONS waited unanswered in the backlog instead.
// Refusing to start, naming both figures, turns that into a configuration
// error found at deployment.
//
// Thread safety: pure functions, except the two that read or set the limit.

#include <cstdint>

#include "core/expected.h"

namespace vlp::server {

// Descriptors besides the robot connections: stdin/out/err (3), the two
// listeners (2), the I/O context's epoll, eventfd and timerfd (3), the map
// store's SQLite database with its WAL, shared-memory and journal files
// (4), concurrent /metrics connections (kMaxMetricsConnections, 8), and a
// margin for libraries, log files and the one connection being refused
// over max_connections (44).
inline constexpr std::uint64_t kReservedDescriptors = 64;

// Ok if max_connections + kReservedDescriptors <= soft_limit; otherwise an
// error naming both figures and how to fix it.
Status check_descriptor_budget(std::uint32_t max_connections, std::uint64_t soft_limit);

// The soft RLIMIT_NOFILE of this process.
Expected<std::uint64_t> descriptor_soft_limit();

// Raises the soft limit to the hard one (what a server may do on its own;
// LimitNOFILE sets both); returns the soft limit in force afterwards.
Expected<std::uint64_t> raise_descriptor_soft_limit();

}  // namespace vlp::server
